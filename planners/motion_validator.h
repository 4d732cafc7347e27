// Motion check with a guarantee (fixing the seed's false negatives, IV.C.1):
// the seed samples theta = (1-s) a + s b at a fixed step of s and misses thin
// obstacles. Here the number of samples n comes from a bound on how far any
// sphere centre can travel along the segment, sum_i |dq_i| lever_i
// (arm_spheres.h; the bound of Schwarzer, Saha and Latombe 2005), so that
// between two consecutive samples no centre travels more than `margin`. Any
// intermediate sphere then lies within margin/2 of a sampled one (a point on a
// path of length <= margin is within margin/2 of one of its ends), and the
// checker inflates every sphere by margin/2: when every sample is free, the
// whole continuous segment is free for the uninflated spheres.
#pragma once

#include <vector>

#include "planners/arm_checker.h"

namespace jenga::planners {

// default margin: 2 mm of sphere travel between samples (1 mm inflation)
constexpr double kDefaultMargin = 0.002;  // m

// the segment is cut into pieces of at most this much joint motion (sum of
// |dq_i|, rad); each piece gets its own bound from the lever arms at its start
constexpr double kPieceMotion = 0.25;  // rad

// the parameters s in (0, 1] (increasing, ending with 1) at which a -> b is
// checked: per piece of at most kPieceMotion, travel_bound_at (the actual lever
// arms at the piece's start, grown by what the joints downstream can change
// along it) sets the number of equal steps, so no sphere centre travels more
// than `margin` between consecutive parameters (a itself is s = 0)
std::vector<double> motion_samples(const ArmSpheres& arm, const JointVector& a, const JointVector& b, double margin);
// the number of checks, motion_samples(...).size()
int motion_steps(const ArmSpheres& arm, const JointVector& a, const JointVector& b, double margin);

class SphereMotionValidator final : public MotionValidator {
 public:
  // `checker` must inflate by at least margin / 2 (checked: std::invalid_argument)
  SphereMotionValidator(const ArmChecker& checker, double margin);

  // checks b first, then the other motion_samples in bisection order (van
  // der Corput over their indices) so a collision mid-segment is found early
  bool check_motion(const JointVector& a, const JointVector& b) const override;
  double margin() const { return margin_; }

 private:
  const ArmChecker& checker_;
  double margin_;
};

}  // namespace jenga::planners
