#include "planners/motion_validator.h"

#include <cmath>
#include <stdexcept>

namespace jenga::planners {

namespace {

// a checker inflating by margin/2 within this much still gives the guarantee
// up to rounding of the inputs themselves
constexpr double kInflationSlack = 1e-12;  // m

}  // namespace

int motion_steps(const ArmSpheres& arm, const JointVector& a, const JointVector& b, double margin) {
  const double travel = travel_bound_at(arm, a, b - a);
  return std::max(1, static_cast<int>(std::ceil(travel / margin)));
}

SphereMotionValidator::SphereMotionValidator(const ArmChecker& checker, double margin)
    : checker_(checker), margin_(margin) {
  if (!(margin > 0.0)) throw std::invalid_argument("motion margin must be positive");
  if (checker.inflation() + kInflationSlack < 0.5 * margin)
    throw std::invalid_argument("checker inflation must be at least margin / 2");
}

bool SphereMotionValidator::check_motion(const JointVector& a, const JointVector& b) const {
  count_motion();
  const int n = motion_steps(checker_.arm(), a, b, margin_);
  const JointVector d = b - a;
  // the end first (a new tree node is usually rejected there), then the
  // interior at s = k/n in bisection order: reversed-bit order over the next
  // power of two, skipping indices past n
  if (!checker_.is_valid(b)) return false;
  if (n == 1) return true;
  int bits = 0;
  while ((1 << bits) < n) ++bits;
  const int size = 1 << bits;
  for (int i = 1; i < size; ++i) {
    int k = 0;
    for (int bit = 0; bit < bits; ++bit)
      if (i & (1 << bit)) k |= 1 << (bits - 1 - bit);
    if (k == 0 || k >= n) continue;
    const JointVector q = a + d * (static_cast<double>(k) / n);
    if (!checker_.is_valid(q)) return false;
  }
  return true;
}

}  // namespace jenga::planners
