// The configuration check of one arm (seed IV.A.1: spheres against spheres,
// here also against boxes): joint limits, the arm's bodies against the world's
// boxes and other arms, and non-adjacent bodies against each other. Broadphase
// per body (its bounding sphere against the box tree's root and the other
// arms' bound), then sphere by sphere, each answer the first hit found.
//
// Two paths give the yes/no answers (is_valid, is_free_grown, is_free_swept):
// the scalar one, and one whose world test (boxes, other arms) runs on AVX2
// (arm_checker_avx2.cpp, chosen at run time when the CPU has it): the bodies'
// broadphase four bounds at a time, then four spheres at a time, with the
// scalar path's arithmetic operation for operation, so both answer alike
// (tests/planners/arm_checker_avx2_test.cpp). The posing (frames, bounds)
// and the self-collision test are the same scalar code on both paths.
// first_collision always takes the scalar path: the first pair it reports
// follows the scalar order, which the SIMD path does not keep.
#pragma once

#include <string>
#include <vector>

#include "planners/collision_world.h"
#include "planners/validity.h"

namespace jenga::planners {

struct CollisionReport {
  enum class Kind { kNone, kJointLimit, kSelf, kBox, kArm };
  Kind kind = Kind::kNone;
  int body = -1;        // this arm's body (0 base .. 6 wrist 3, 7 tool), or the joint for kJointLimit
  int other = -1;       // kSelf: the other body; kBox: index into world.boxes(); kArm: arm index
  int other_body = -1;  // kArm: the other arm's body
  bool collision() const { return kind != Kind::kNone; }
};

// e.g. "tool against box 'block 17'", "wrist_3 against upper_arm"
std::string describe(const CollisionReport& report, const ArmModel& model, const CollisionWorld& world);

// added to every growth of the swept test: far above the rounding of the
// forward kinematics (~1e-15 m), so a swept test that clears a run of samples
// agrees with the configuration check at each of them (motion_validator.h)
constexpr double kSweptSlack = 1e-9;  // m

// which implementation answers the yes/no checks
enum class CheckPath { kScalar, kAvx2 };
bool cpu_has_avx2();  // checked once; false off x86-64
// kAvx2 where the CPU has it, else kScalar
CheckPath best_check_path();

namespace detail {
struct Posed;  // arm_checker_detail.h
// the home spheres in groups of four lanes, structure of arrays: x[4] y[4]
// z[4] r[4] per group, a body's groups in a row, its last group padded with
// copies of the body's first sphere (a copy changes no yes/no answer)
struct SphereLanes {
  static constexpr int kLanes = 4;
  static constexpr int kGroupDoubles = 4 * kLanes;
  std::vector<double> data;                       // groups * kGroupDoubles
  std::array<int, kNumBodies + 1> first_group{};  // body b owns groups [first_group[b], first_group[b + 1])
};
SphereLanes make_sphere_lanes(const ArmSpheres& arm);
}  // namespace detail

class ArmChecker final : public ValidityChecker {
 public:
  // every sphere is grown by `inflation` (m): the motion validator's margin / 2
  // makes its sampled checks safe for the continuous motion (motion_validator.h)
  ArmChecker(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB, const CollisionWorld& world,
             double inflation);

  bool is_valid(const JointVector& q) const override;
  // the first colliding pair found (same order as is_valid), for diagnostics
  CollisionReport first_collision(const JointVector& q) const;

  // the swept test of the hierarchical motion check (motion_validator.h):
  // true if at q every sphere and capsule of body b, grown by grow[b] on top
  // of the inflation, is free of the world and of the non-adjacent bodies
  // (grown likewise). Joint limits are not checked. Counts as one check.
  using Growth = std::array<double, kNumBodies>;
  bool is_free_grown(const JointVector& q, const Growth& grow) const;
  // the same with each body grown by body_travel_bound(q, D) + kSweptSlack:
  // how far it can travel along any straight joint path from q that moves
  // joint i by at most D[i] (arm_spheres.h)
  bool is_free_swept(const JointVector& q, const JointVector& D) const;

  const ArmSpheres& arm() const { return arm_; }
  const Eigen::Isometry3d& X_WB() const { return X_WB_; }
  const CollisionWorld& world() const { return world_; }
  double inflation() const { return inflation_; }

  // best_check_path() unless set; set_path(kAvx2) throws std::invalid_argument
  // on a CPU without AVX2
  void set_path(CheckPath path);
  CheckPath path() const { return path_; }

 private:
  friend struct ArmCheckerAvx2;
  CollisionReport check(const JointVector& q, const Growth& grow, bool limits, const JointVector* swept = nullptr) const;
  // the yes/no form of check, by path_
  bool collides(const JointVector& q, const Growth& grow, bool limits, const JointVector* swept = nullptr) const;
  // the stages of check, shared by both paths: the joint limits (true, and
  // rep set, on a joint outside them); the arm posed at q; then the world
  // (boxes, other arms), then self
  bool outside_limits(const JointVector& q, CollisionReport& rep) const;
  detail::Posed posed_at(const JointVector& q, const Growth& grow, const JointVector* swept) const;
  CollisionReport world_scalar(const detail::Posed& posed) const;
  CollisionReport self(const detail::Posed& posed) const;
  bool world_avx2(const detail::Posed& posed) const;  // arm_checker_avx2.cpp

  const ArmSpheres& arm_;
  Eigen::Isometry3d X_WB_;
  const CollisionWorld& world_;
  double inflation_;
  CheckPath path_;
  detail::SphereLanes lanes_;
};

}  // namespace jenga::planners
