#include "planners/motion_validator.h"

#include <algorithm>
#include <array>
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

SphereMotionValidator::SphereMotionValidator(const ArmChecker& checker, double margin, MotionCheck mode)
    : checker_(checker), margin_(margin), mode_(mode) {
  if (!(margin > 0.0)) throw std::invalid_argument("motion margin must be positive");
  if (checker.inflation() + kInflationSlack < 0.5 * margin)
    throw std::invalid_argument("checker inflation must be at least margin / 2");
}

bool SphereMotionValidator::check_motion(const JointVector& a, const JointVector& b) const {
  count_motion();
  // the end first (a new tree node is usually rejected there)
  if (!checker_.is_valid(b)) return false;
  const std::vector<double> s = motion_samples(checker_.arm(), a, b, margin_);
  if (s.size() <= 1) return true;
  const JointVector d = b - a;
  return mode_ == MotionCheck::kDiscrete ? discrete(a, d, s) : hierarchical(a, d, s);
}

bool SphereMotionValidator::discrete(const JointVector& a, const JointVector& d, const std::vector<double>& s) const {
  const int n = static_cast<int>(s.size()) - 1;  // the interior samples, s[0..n-1]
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

bool SphereMotionValidator::hierarchical(const JointVector& a, const JointVector& d, const std::vector<double>& s) const {
  const int n = static_cast<int>(s.size()) - 1;  // the interior samples, s[0..n-1]
  const ArmSpheres& arm = checker_.arm();
  const ArmModel& model = *arm.model;
  // a FIFO of runs [lo, hi] of sample indices (breadth first: coarse runs
  // everywhere before fine ones); a run splits into two disjoint halves, so
  // fewer than 2n ever enter
  std::vector<std::array<int, 2>> runs;
  runs.reserve(64);
  runs.push_back({0, n - 1});
  auto sample = [&](int k) -> JointVector { return a + d * s[k]; };
  for (size_t head = 0; head < runs.size(); ++head) {
    const auto [lo, hi] = runs[head];
    if (hi - lo + 1 <= kExactRun) {
      for (int k = lo; k <= hi; ++k)
        if (!checker_.is_valid(sample(k))) return false;
      continue;
    }
    const JointVector q_lo = sample(lo), q_hi = sample(hi);
    const JointVector q_m = a + d * (0.5 * (s[lo] + s[hi]));
    bool in_limits = true;
    for (int i = 0; i < kNumJoints; ++i) {
      const JointLimits& l = model.limits[i];
      in_limits = in_limits && q_lo[i] >= l.lower && q_lo[i] <= l.upper && q_hi[i] >= l.lower && q_hi[i] <= l.upper;
    }
    if (in_limits) {
      JointVector D;
      for (int i = 0; i < kNumJoints; ++i) D[i] = std::max(std::abs(q_lo[i] - q_m[i]), std::abs(q_hi[i] - q_m[i]));
      if (checker_.is_free_swept(q_m, D)) continue;
    }
    // not cleared at once: both halves
    const int mid = lo + (hi - lo) / 2;
    runs.push_back({lo, mid});
    runs.push_back({mid + 1, hi});
  }
  return true;
}

}  // namespace jenga::planners
