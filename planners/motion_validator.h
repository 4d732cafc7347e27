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

// how SphereMotionValidator visits the samples; both give the same answer
enum class MotionCheck {
  // every sample checked, b first, then the others in bisection order
  kDiscrete,
  // the same samples, with whole runs of them cleared at once by one swept
  // test (below); the answer is exactly the discrete one
  kHierarchical,
};

// The hierarchical check. For a run of consecutive samples k = lo..hi, with
// q_m = a + (b - a) s_m at the run's middle parameter s_m and
// D_i = max_k |q_k,i - q_m,i| (taken at the run's ends: a + d s is monotone
// in s also in floating point), every point of body B travels at most G_B
// along the straight joint path q_m -> q_k, where
//   G_B = sum_i D_i min(lever_i(B), dist_i(B) + sum_{j>i} D_j lever_j(B))
// (ArmChecker::is_free_swept: dist_i(B) bounds the distance of B's points
// from axis i at q_m, and only joints j > i change it; Body::lever per body).
// So if at q_m every sphere and capsule of every body B, grown by
// G_B + kSweptSlack, is free (against the world, and pairwise for
// self-collision with both sides grown), then at every sample of the run each
// inflated sphere is free with kSweptSlack to spare, which covers the
// rounding of the forward kinematics: the discrete check says "free" at each
// of them. Joint limits are checked at the run's two ends (monotone, so they
// bound the run). When the swept test fails, the run's two halves are
// queued, breadth first (coarse runs everywhere before fine ones, so a
// collision anywhere is narrowed down early); runs of kExactRun samples or
// fewer are checked sample by sample. (Checking the failed run's middle
// sample exactly first cost 6 % more instructions over the bench's plans.) No sample, b included, is skipped unless proven free, so
// the answer is the discrete check's (tested on thousands of segments,
// near-contact ones included: motion_validator_test).
constexpr int kExactRun = 2;          // samples; shorter runs are checked one by one
static_assert(kExactRun >= 1, "a run of one sample is checked, never split");

class SphereMotionValidator final : public MotionValidator {
 public:
  // `checker` must inflate by at least margin / 2 (checked: std::invalid_argument)
  SphereMotionValidator(const ArmChecker& checker, double margin, MotionCheck mode = MotionCheck::kHierarchical);

  // checks b first, then the interior motion_samples: in bisection order (van
  // der Corput over their indices) for kDiscrete, by the swept test above,
  // breadth first, for kHierarchical
  bool check_motion(const JointVector& a, const JointVector& b) const override;
  double margin() const { return margin_; }
  MotionCheck mode() const { return mode_; }

 private:
  bool discrete(const JointVector& a, const JointVector& d, const std::vector<double>& s) const;
  bool hierarchical(const JointVector& a, const JointVector& d, const std::vector<double>& s) const;

  const ArmChecker& checker_;
  double margin_;
  MotionCheck mode_;
};

}  // namespace jenga::planners
