#include "planners/motion_validator.h"

#include <cmath>
#include <stdexcept>

namespace jenga::planners {

namespace {

// a checker inflating by margin/2 within this much still gives the guarantee
// up to rounding of the inputs themselves
constexpr double kInflationSlack = 1e-12;  // m

}  // namespace

std::vector<double> motion_samples(const ArmSpheres& arm, const JointVector& a, const JointVector& b, double margin) {
  const JointVector d = b - a;
  const int pieces = std::max(1, static_cast<int>(std::ceil(d.cwiseAbs().sum() / kPieceMotion)));
  std::vector<double> s;
  for (int k = 0; k < pieces; ++k) {
    const double s0 = static_cast<double>(k) / pieces;
    const double travel = travel_bound_at(arm, a + s0 * d, d / pieces);
    const int n = std::max(1, static_cast<int>(std::ceil(travel / margin)));
    for (int j = 1; j <= n; ++j) s.push_back(j == n ? static_cast<double>(k + 1) / pieces : s0 + static_cast<double>(j) / (n * pieces));
  }
  s.back() = 1.0;
  return s;
}

int motion_steps(const ArmSpheres& arm, const JointVector& a, const JointVector& b, double margin) {
  return static_cast<int>(motion_samples(arm, a, b, margin).size());
}

SphereMotionValidator::SphereMotionValidator(const ArmChecker& checker, double margin)
    : checker_(checker), margin_(margin) {
  if (!(margin > 0.0)) throw std::invalid_argument("motion margin must be positive");
  if (checker.inflation() + kInflationSlack < 0.5 * margin)
    throw std::invalid_argument("checker inflation must be at least margin / 2");
}

bool SphereMotionValidator::check_motion(const JointVector& a, const JointVector& b) const {
  count_motion();
  // the end first (a new tree node is usually rejected there)
  if (!checker_.is_valid(b)) return false;
  const std::vector<double> s = motion_samples(checker_.arm(), a, b, margin_);
  const int n = static_cast<int>(s.size()) - 1;  // the interior samples, s[0..n-1]
  if (n <= 0) return true;
  const JointVector d = b - a;
  // reversed-bit order over the next power of two, skipping indices past n
  int bits = 0;
  while ((1 << bits) < n) ++bits;
  const int size = 1 << bits;
  for (int i = 0; i < size; ++i) {
    int k = 0;
    for (int bit = 0; bit < bits; ++bit)
      if (i & (1 << bit)) k |= 1 << (bits - 1 - bit);
    if (k >= n) continue;
    if (!checker_.is_valid(a + d * s[k])) return false;
  }
  return true;
}

}  // namespace jenga::planners
