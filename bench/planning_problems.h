// The fixed planning problems of the game, shared by bench/planning_bench and
// the planner tests: the pusher reaching into levels of the nominal 18-level
// tower (pre-push poses on a block's axis), from one face of the tower to the
// other and from level to level, the stacker reaching its pull and place
// poses, with and without the other arm standing in the way. Goals are tool
// poses solved by the closed-form IK (the collision-free solution nearest the
// home configuration), so the set follows the model if ur3.json changes.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "planners/arm_checker.h"
#include "planners/scene_boxes.h"
#include "robots/ik.h"
#include "robots/lie.h"

namespace jenga::bench {

using planners::ArmChecker;
using planners::ArmSpheres;
using planners::CollisionWorld;
using planners::ObstacleArm;
using planners::ObstacleBox;
using planners::SceneBoxesDef;

constexpr double kApproach = 0.03;    // m from the block end to the stick tip (pre-push)
constexpr double kProtrusion = 0.04;  // m the pushed block sticks out on the stacker's side

enum class Arm { kPusher, kStacker };

struct ArmPose {
  Arm arm = Arm::kPusher;
  std::string name;
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
};

// a tool frame whose z axis is `z` and x axis as near `x_hint` as possible
inline Eigen::Isometry3d tool_frame(const Eigen::Vector3d& p, const Eigen::Vector3d& z, const Eigen::Vector3d& x_hint) {
  const Eigen::Vector3d zz = z.normalized();
  const Eigen::Vector3d x = (x_hint - x_hint.dot(zz) * zz).normalized();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = zz.cross(x);
  X.linear().col(2) = zz;
  X.translation() = p;
  return X;
}

inline double level_z(const SceneBoxesDef& d, int level) {
  return d.table_top_z + d.pedestal_size.z() + (level + 0.5) * d.block.z();
}

// the pusher's stick on the block's axis, kApproach before its near end,
// pushing +x on even levels and +y on odd ones (the faces toward the pusher's base)
inline ArmPose pre_push(const SceneBoxesDef& d, int level, int slot) {
  const double off = (slot - 1) * d.block.y();
  const double end = 0.5 * d.block.x() + kApproach;
  const bool along_x = level % 2 == 0;
  const Eigen::Vector3d p = along_x ? Eigen::Vector3d(-end, off, level_z(d, level)) : Eigen::Vector3d(off, -end, level_z(d, level));
  const Eigen::Vector3d z = along_x ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return {Arm::kPusher, "pre-push L" + std::to_string(level) + "s" + std::to_string(slot),
          tool_frame(p, z, -Eigen::Vector3d::UnitZ())};
}

// the stacker's cup pointing down, kApproach above the middle of the pushed
// block's protruding end; the tool's x (toward the cup from the flange, for
// the L-shaped suction tool) points at the tower, so the wrist stays outside it
inline ArmPose pre_pull(const SceneBoxesDef& d, int level, int slot) {
  const double off = (slot - 1) * d.block.y();
  const double along = 0.5 * d.block.x() + 0.5 * kProtrusion;
  const bool along_x = level % 2 == 0;
  const double z = level_z(d, level) + 0.5 * d.block.z() + kApproach;
  const Eigen::Vector3d p = along_x ? Eigen::Vector3d(along, off, z) : Eigen::Vector3d(off, along, z);
  const Eigen::Vector3d toward_tower = along_x ? -Eigen::Vector3d::UnitX() : -Eigen::Vector3d::UnitY();
  return {Arm::kStacker, "pre-pull L" + std::to_string(level) + "s" + std::to_string(slot),
          tool_frame(p, -Eigen::Vector3d::UnitZ(), toward_tower)};
}

// the stacker above the next slot of the top, the cup pointing down, `clearance`
// above it, the tool's x pointing away from the stacker's base
inline ArmPose pre_place(const SceneBoxesDef& d, int slot, double clearance = 0.03) {
  const int level = d.levels;
  const double off = (slot - 1) * d.block.y();
  const bool along_x = level % 2 == 0;
  const double top = level_z(d, level) + 0.5 * d.block.z() + clearance;
  const Eigen::Vector3d p = along_x ? Eigen::Vector3d(0, off, top) : Eigen::Vector3d(off, 0, top);
  return {Arm::kStacker, "pre-place s" + std::to_string(slot), tool_frame(p, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d(-1, -1, 0))};
}

// a resting pose off to the arm's outer side
inline ArmPose park(Arm arm) {
  const double s = arm == Arm::kPusher ? -1.0 : 1.0;
  const Eigen::Vector3d p(s * 0.32, s * 0.05, 0.25);
  return {arm, arm == Arm::kPusher ? "pusher park" : "stacker park", tool_frame(p, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX())};
}

struct GameArms {
  const ArmModel& model;
  ArmSpheres pusher;
  ArmSpheres stacker;
  explicit GameArms(const ArmModel& m)
      : model(m), pusher(planners::build_arm_spheres(m, "stick")), stacker(planners::build_arm_spheres(m, "suction")) {}
  const ArmSpheres& spheres(Arm a) const { return a == Arm::kPusher ? pusher : stacker; }
  static Eigen::Isometry3d base(Arm a) { return a == Arm::kPusher ? planners::pusher_base() : planners::stacker_base(); }
  const Eigen::Isometry3d& X_FT(Arm a) const { return model.tool(a == Arm::kPusher ? "stick" : "suction").X_FT; }
};

// the collision-free IK solution of `pose` nearest the home configuration, in
// the world `world` with the planner's inflation; nullopt if there is none
inline std::optional<JointVector> solve_pose(const GameArms& arms, const ArmPose& pose, const CollisionWorld& world,
                                             double inflation) {
  const AnalyticIk ik(arms.model);
  const Eigen::Isometry3d X_BT = GameArms::base(pose.arm).inverse() * pose.X_WT;
  AnalyticIkResult r = ik.solve(X_BT, arms.X_FT(pose.arm));
  const ArmChecker checker(arms.spheres(pose.arm), GameArms::base(pose.arm), world, inflation);
  std::optional<JointVector> best;
  double best_d = 1e300;
  for (const IkSolution& s : r.solutions) {
    const JointVector q = unwrap_near(arms.model, s.q, JointVector::Zero());
    if (!checker.is_valid(q)) continue;
    if (q.norm() < best_d) {
      best_d = q.norm();
      best = q;
    }
  }
  return best;
}

struct Problem {
  std::string name;
  Arm arm = Arm::kPusher;
  JointVector start = JointVector::Zero();
  JointVector goal = JointVector::Zero();
  std::optional<JointVector> other_q;  // the other arm standing still, if in the scene
  int pushed_block = -1;               // a block pushed out by kProtrusion, or -1
};

// the boxes of a problem: the nominal tower with the pushed block moved out along its axis
inline std::vector<ObstacleBox> problem_boxes(const std::vector<ObstacleBox>& boxes, int pushed_block) {
  std::vector<ObstacleBox> out = boxes;
  for (ObstacleBox& b : out)
    if (b.id == pushed_block && pushed_block >= 0) b.X_WO.translation() += b.X_WO.linear().col(0) * kProtrusion;
  return out;
}

// the world of a problem: table, pedestal, tower, and the other arm if present
inline CollisionWorld problem_world(const GameArms& arms, const std::vector<ObstacleBox>& nominal, const Problem& p) {
  const std::vector<ObstacleBox> boxes = problem_boxes(nominal, p.pushed_block);
  std::vector<ObstacleArm> others;
  if (p.other_q) {
    const Arm other = p.arm == Arm::kPusher ? Arm::kStacker : Arm::kPusher;
    others.push_back({&arms.spheres(other), GameArms::base(other), *p.other_q, other == Arm::kPusher ? "pusher" : "stacker"});
  }
  return CollisionWorld(boxes, others);
}

// the fixed problem set; every start and goal is checked collision-free in its
// world (problems whose poses have no free IK solution are left out, and the
// count is reported by the bench)
inline std::vector<Problem> game_problems(const GameArms& arms, const std::vector<ObstacleBox>& boxes, double inflation) {
  const SceneBoxesDef d;
  struct Spec {
    ArmPose from, to;
    std::optional<ArmPose> other;
    int pushed = -1;  // block id pushed out (level * 3 + slot)
  };
  const ArmPose pusher_home{Arm::kPusher, "pusher home", {}};
  std::vector<Spec> specs = {
      // the pusher into levels, from its park pose
      {park(Arm::kPusher), pre_push(d, 2, 1), {}},
      {park(Arm::kPusher), pre_push(d, 9, 0), {}},
      {park(Arm::kPusher), pre_push(d, 14, 2), {}},
      {park(Arm::kPusher), pre_push(d, 1, 1), {}},
      // level to level on the same face
      {pre_push(d, 2, 0), pre_push(d, 12, 2), {}},
      {pre_push(d, 5, 1), pre_push(d, 15, 1), {}},
      // around the tower: from the x face (even levels) to the y face (odd levels)
      {pre_push(d, 4, 0), pre_push(d, 11, 2), {}},
      {pre_push(d, 16, 2), pre_push(d, 3, 0), {}},
      {pre_push(d, 8, 1), pre_push(d, 7, 1), {}},
      {pre_push(d, 10, 2), pre_push(d, 1, 0), {}},
      // the stacker: pull poses and the top
      {park(Arm::kStacker), pre_pull(d, 6, 1), {}},
      {park(Arm::kStacker), pre_place(d, 1), {}},
      {pre_pull(d, 5, 1), pre_place(d, 0), {}},
      {pre_place(d, 2), pre_pull(d, 12, 1), {}},
      {pre_pull(d, 3, 0), pre_pull(d, 10, 2), {}},
      {pre_pull(d, 13, 1), pre_pull(d, 4, 1), {}},
      // with the other arm in the way
      {park(Arm::kPusher), pre_push(d, 6, 1), pre_pull(d, 6, 1)},
      {pre_push(d, 2, 1), pre_push(d, 13, 1), pre_place(d, 1)},
      {pre_push(d, 9, 2), pre_push(d, 4, 0), pre_pull(d, 9, 2)},
      {park(Arm::kStacker), pre_pull(d, 8, 1), pre_push(d, 8, 1)},
      {pre_pull(d, 11, 1), pre_place(d, 1), pre_push(d, 3, 1)},
      {pre_place(d, 0), pre_pull(d, 2, 1), pre_push(d, 14, 0)},
      {park(Arm::kPusher), pre_push(d, 17, 1), pre_place(d, 2)},
      {pre_pull(d, 7, 0), pre_pull(d, 16, 2), park(Arm::kPusher)},
      // after a push and the Cartesian retreat, the pushed block sticking out
      {pre_push(d, 6, 1), pre_push(d, 13, 1), {}, 3 * 6 + 1},
      {pre_push(d, 9, 0), pre_push(d, 2, 2), {}, 3 * 9 + 0},
      {park(Arm::kStacker), pre_pull(d, 12, 2), {}, 3 * 12 + 2},
      {pre_place(d, 1), pre_pull(d, 3, 1), pre_push(d, 3, 1), 3 * 3 + 1},
  };
  std::vector<Problem> out;
  for (const Spec& s : specs) {
    Problem p;
    p.arm = s.to.arm;
    p.pushed_block = s.pushed;
    p.name = (p.arm == Arm::kPusher ? "pusher: " : "stacker: ") + s.from.name + " -> " + s.to.name;
    if (s.other) {
      const CollisionWorld plain(problem_boxes(boxes, s.pushed), {});
      const auto q = solve_pose(arms, *s.other, plain, inflation);
      if (!q) continue;
      p.other_q = *q;
      p.name += " (other arm at " + s.other->name + ")";
    }
    const CollisionWorld world = problem_world(arms, boxes, p);
    const auto a = solve_pose(arms, s.from, world, inflation);
    const auto b = solve_pose(arms, s.to, world, inflation);
    if (!a || !b) continue;
    p.start = *a;
    p.goal = *b;
    out.push_back(p);
  }
  return out;
}

}  // namespace jenga::bench
