#include "game/skills/build.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/vision/scatter.h"
#include "game/planning_scene.h"
#include "game/skills/place.h"

namespace jenga::game {

namespace {

const Eigen::Vector3d kUp_W(0, 0, 1);
constexpr int kCupRolls = 8;  // the cup is round: any roll about its axis will do
// ids of the camera's blocks in the planner's view, apart from physics' ids
constexpr uint32_t kSeenIdBase = 100000;
// a failed pick is not tried again at a detection this close to it
constexpr double kSamePlace = 0.01;  // m
// a placed block is judged in the slot nearest its centre, if within this
constexpr double kSlotTolerance = 0.012;  // m, half a block width

}  // namespace

const char* to_string(BuildPhase p) {
  switch (p) {
    case BuildPhase::kDetect: return "detecting";
    case BuildPhase::kApproach: return "approaching";
    case BuildPhase::kDescend: return "descending";
    case BuildPhase::kGrip: return "gripping";
    case BuildPhase::kLift: return "lifting";
    case BuildPhase::kCarry: return "carrying";
    case BuildPhase::kPlace: return "placing";
    case BuildPhase::kRelease: return "releasing";
    case BuildPhase::kRetreat: return "rising";
    case BuildPhase::kSettle: return "settling";
    case BuildPhase::kHome: return "returning";
    case BuildPhase::kDone: return "done";
  }
  return "unknown";
}

std::vector<Eigen::AlignedBox2d> build_scatter_regions() {
  // the stacker stands at (0.2, 0.2): these bands on either side of it lie
  // 0.12..0.40 m from its base (the cup reaches the table pointing down),
  // at least 9 cm from the tower axis and on the far side from the pusher
  return {Eigen::AlignedBox2d(Eigen::Vector2d(0.10, -0.12), Eigen::Vector2d(0.42, 0.06)),
          Eigen::AlignedBox2d(Eigen::Vector2d(-0.12, 0.10), Eigen::Vector2d(0.06, 0.42)),
          Eigen::AlignedBox2d(Eigen::Vector2d(0.33, 0.06), Eigen::Vector2d(0.50, 0.36)),
          Eigen::AlignedBox2d(Eigen::Vector2d(0.06, 0.33), Eigen::Vector2d(0.36, 0.44))};
}

TowerDef build_tower_def(const TowerDef& base, const BuildDef& def) {
  TowerDef t = base;
  t.levels = def.blocks / kBlocksPerLevel;
  t.lateral_gap = def.lateral_gap;
  return t;
}

VisionConfig build_vision_config(const SceneDef& scene, const TowerDef& target) {
  VisionConfig vision = default_vision_config();
  vision.table_top_z = scene.table_top_z;
  vision.block_size = Eigen::Vector3d(target.length, target.width, target.height);
  return vision;
}

std::vector<BlockPose> build_scatter(const SceneDef& scene, const TowerDef& tower, int blocks, uint64_t seed) {
  if (blocks != 24 && blocks != 54)
    throw std::invalid_argument("build.blocks: must be 24 or 54 (got " + std::to_string(blocks) + ")");
  // the sizes of a toleranced tower of as many blocks, drawn with the seed
  TowerDef sizes = tower;
  sizes.levels = blocks / kBlocksPerLevel;
  sizes.seed = seed;
  SceneDef roomy = scene;
  roomy.max_levels = std::max(scene.max_levels, sizes.levels);
  const std::vector<BlockPose> drawn = toleranced_tower_layout(sizes, roomy);
  ScatterOptions so;
  so.count = blocks;
  so.seed = seed;
  so.regions = build_scatter_regions();
  if (blocks == 54) {
    // 54 blocks do not fit in the 24-block bands: the whole table the
    // stacker's cup reaches pointing down (0.12..0.40 m from its base), but
    // for the tower site and the pusher's side of the table
    const Eigen::Vector2d base = scene.arms[arm_index(ArmId::kStacker)].X_WB.translation().head<2>();
    so.regions = {Eigen::AlignedBox2d(Eigen::Vector2d(-0.57, -0.42), Eigen::Vector2d(0.57, 0.42))};
    so.reach_center = base;
    so.reach_min = 0.12;
    so.reach_max = 0.40;
    so.keep_out = {Eigen::AlignedBox2d(Eigen::Vector2d(-0.10, -0.10), Eigen::Vector2d(0.10, 0.10)),
                   Eigen::AlignedBox2d(Eigen::Vector2d(-0.60, -0.45), Eigen::Vector2d(0.06, 0.06))};
  }
  so.block_size = Eigen::Vector3d(tower.length, tower.width, tower.height);
  so.table_top_z = scene.table_top_z;
  so.max_attempts = 4000000;
  std::vector<BlockInput> placed;
  try {
    placed = scatter_blocks(so);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument("build.blocks: " + std::to_string(blocks) +
                                " blocks do not fit, apart, on the table within the stacker's reach (" + e.what() + ")");
  }
  std::vector<BlockPose> out;
  for (size_t i = 0; i < placed.size(); ++i) {
    BlockPose b;
    b.id = static_cast<uint32_t>(i);
    b.level = b.slot = -1;
    b.size = drawn[i].size;
    b.X_WB = placed[i].X_WB;
    b.X_WB.translation().z() = scene.table_top_z + 0.5 * b.size.z();
    out.push_back(b);
  }
  return out;
}

Build::Build(World& world, const planners::ArmSpheres& pusher_spheres, const planners::ArmSpheres& stacker_spheres,
             const TurnDef& turn_def, const BuildDef& def, const TowerDef& target, uint64_t seed,
             std::unique_ptr<Perception> perception)
    : world_(world),
      def_(def),
      target_(target),
      slots_(target, world.scene(), {}),
      planner_(world, pusher_spheres, stacker_spheres, turn_def, seed),
      vision_(build_vision_config(world.scene(), target)),
      perception_(std::move(perception)) {
  if (!perception_) throw std::invalid_argument("build: no perception");
  progress_.total = def.blocks;
  progress_.start_time = world.time();
  block_start_ = world.time();
  progress_.phase = to_string(phase());
}

Build::~Build() = default;

void Build::before_step() {
  // the first look happens on the stepping thread (a camera's GL context
  // belongs to the thread that made it), not where the game was constructed
  if (!started_) {
    started_ = true;
    enter(BuildPhase::kDetect);
    if (done()) return;
  }
  planner_.before_step();
}

void Build::fail(const std::string& failure, const std::string& reason) {
  progress_.failure = failure;
  progress_.reason = reason;
  progress_.ok = false;
  progress_.done = true;
  progress_.end_time = world_.time();
  if (world_.suction_on(ArmId::kStacker)) world_.set_suction(ArmId::kStacker, false);
  planner_.hold_all();
  runner_.end(BuildPhase::kDone);
  progress_.phase = to_string(phase());
}

bool Build::check(const std::optional<SkillError>& error) {
  if (error) fail(error->code, error->message);
  return !error;
}

LevelSlot Build::slot_of_index(int k) const {
  static constexpr int kOrder[kBlocksPerLevel] = {1, 0, 2};  // middle first: a single block in the middle stands
  return {k / kBlocksPerLevel, kOrder[k % kBlocksPerLevel]};
}

void Build::look() {
  const std::vector<BlockDetection> dets = perception_->look(world_);
  seen_.clear();
  const Eigen::Vector2d tower_c = world_.scene().pedestal_center;
  for (size_t i = 0; i < dets.size(); ++i) {
    const BlockDetection& d = dets[i];
    // several touching blocks, or one cut by the picture's edge: no pose to trust
    if (d.merged || d.touches_border) continue;
    if ((Eigen::Vector2d(d.pose.x, d.pose.y) - tower_c).norm() < def_.tower_zone) continue;
    seen_.push_back({d.pose, kSeenIdBase + static_cast<uint32_t>(i)});
  }
  ++progress_.looks;
  progress_.detected = static_cast<int>(seen_.size());
}

void Build::update_view() {
  std::vector<BlockState> view;
  for (const auto& [id, slot] : placed_) view.push_back(world_.block(BlockId{id}));
  for (const Seen& s : seen_) {
    BlockState b;
    b.id = BlockId{s.view_id};
    b.size = vision_.block_size;
    b.X_WB.linear() = Eigen::AngleAxisd(s.pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    b.X_WB.translation() = Eigen::Vector3d(s.pose.x, s.pose.y, vision_.table_top_z + 0.5 * b.size.z());
    view.push_back(b);
  }
  planner_.set_block_view(view);
}

void Build::skip_current(const std::string&) {
  if (current_) unreachable_.emplace_back(current_->pose.x, current_->pose.y);
}

void Build::enter(BuildPhase p) {
  runner_.begin(p, world_.time());
  progress_.phase = to_string(p);
  switch (p) {
    case BuildPhase::kDetect: {
      if (progress_.placed == progress_.total) {
        enter(BuildPhase::kHome);
        return;
      }
      look();
      update_view();
      // nearest the tower first: the shortest carries; ties by the picture's order
      std::vector<const Seen*> order;
      for (const Seen& s : seen_) {
        bool tried = false;
        for (const Eigen::Vector2d& u : unreachable_)
          if ((Eigen::Vector2d(s.pose.x, s.pose.y) - u).norm() < kSamePlace) tried = true;
        if (!tried) order.push_back(&s);
      }
      const Eigen::Vector2d tower_c = world_.scene().pedestal_center;
      std::stable_sort(order.begin(), order.end(), [&](const Seen* a, const Seen* b) {
        return (Eigen::Vector2d(a->pose.x, a->pose.y) - tower_c).norm() <
               (Eigen::Vector2d(b->pose.x, b->pose.y) - tower_c).norm();
      });
      const LevelSlot next = slot_of_index(progress_.placed);
      const Eigen::Isometry3d X_slot = slots_.slot_pose(next);
      std::string last = "the camera sees no block left on the table";
      // a block picked with a roll that cannot place it stops the build at the
      // carry: first the blocks that can be picked with a roll that places
      // them, then (pick_for_carry off: at once) any roll
      const auto pick = [&](const Seen* s, bool placeable_only) {
        const Eigen::Vector3d top(s->pose.x, s->pose.y, vision_.table_top_z + vision_.block_size.z());
        const Eigen::Vector3d x_W(std::cos(s->pose.yaw), std::sin(s->pose.yaw), 0.0);
        Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
        X_WB.linear() = Eigen::AngleAxisd(s->pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        X_WB.translation() = top - kUp_W * (0.5 * vision_.block_size.z());
        const Eigen::Isometry3d grip = tool_frame(top + kUp_W * def_.standoff, -kUp_W, x_W, 0.0);
        // the cup's roll fixes how the block hangs from the L-shaped tool, and
        // so where the wrist must be to place it: rolls that can place it first
        std::vector<Eigen::Isometry3d> goals, fallback;
        for (const Eigen::Isometry3d& hover : rolled(translated(grip, kUp_W * def_.hover), kCupRolls)) {
          const Eigen::Isometry3d X_TB = translated(hover, -kUp_W * def_.hover).inverse() * X_WB;
          bool placeable = false;
          for (double turn : {0.0, std::numbers::pi}) {
            const Eigen::Isometry3d place = translated(X_slot, kUp_W * def_.place_drop) *
                                            Eigen::Isometry3d(Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ())) *
                                            X_TB.inverse();
            placeable = placeable || planner_.reachable(ArmId::kStacker, translated(place, kUp_W * def_.hover),
                                                        {-kUp_W * def_.hover, kUp_W * def_.hover}, {});
          }
          (placeable ? goals : fallback).push_back(hover);
        }
        if (placeable_only) {
          fallback.clear();
          if (goals.empty()) return false;
        }
        std::vector<int> tiers(goals.size(), 0);
        goals.insert(goals.end(), fallback.begin(), fallback.end());
        tiers.resize(goals.size(), 1);
        current_ = *s;
        FreeMoveRequest move;
        move.goals = std::move(goals);
        move.what = "reach the block on the table";
        move.follow_up = {-kUp_W * def_.hover, kUp_W * def_.hover};
        move.line_skip = {s->view_id};
        move.tiers = std::move(tiers);
        // after the lift the carry starts with the block in the cup
        if (def_.pick_for_carry) move.grip = FollowUpGrip{1, s->view_id, X_WB, vision_.block_size};
        const auto error = planner_.plan_free(ArmId::kStacker, move, &last_goal_);
        if (!error) {
          grip_X_WT_ = translated(last_goal_, -kUp_W * def_.hover);
          enter(BuildPhase::kApproach);  // (under way: nothing more to plan)
          return true;
        }
        last = error->message;
        return false;
      };
      if (def_.pick_for_carry)
        for (const Seen* s : order)
          if (pick(s, true)) return;
      for (const Seen* s : order) {
        if (pick(s, false)) return;
        skip_current(last);
      }
      current_.reset();
      fail("no_block", "block " + std::to_string(progress_.placed + 1) + " of " + std::to_string(progress_.total) +
                           ": " + last + " (" + std::to_string(seen_.size()) + " seen on the table)");
      return;
    }
    case BuildPhase::kApproach:
      break;
    case BuildPhase::kDescend:
      check(planner_.plan_line(ArmId::kStacker, grip_X_WT_, def_.cartesian_speed, "descend onto the block",
                               {current_->view_id}));
      break;
    case BuildPhase::kGrip:
      world_.set_suction(ArmId::kStacker, true);
      break;
    case BuildPhase::kLift: {
      const Eigen::Isometry3d up = translated(world_.tool_pose(ArmId::kStacker), kUp_W * def_.hover);
      check(planner_.plan_line(ArmId::kStacker, up, def_.cartesian_speed, "lift the block", {}));
      break;
    }
    case BuildPhase::kCarry: {
      target_slot_ = slot_of_index(progress_.placed);
      const Eigen::Isometry3d X_WR = release_pose(slots_.slot_pose(target_slot_), def_.place_drop);
      const WorldSnapshot snap = world_.snapshot();
      const ArmSnapshot& st = snap.arms[arm_index(ArmId::kStacker)];
      const Eigen::Isometry3d X_WB_seen = st.X_WT * X_TB_;
      // the block is symmetric end for end: either way round (game/skills/place.h)
      FreeMoveRequest move;
      move.goals = carry_goals(X_WR, X_TB_, st.X_WT, def_.hover);
      move.what = "carry the block over the tower";
      move.follow_up = carry_follow_up(def_.hover);
      move.attached = {carried_block_capsule(st.X_WF, X_WB_seen, vision_.block_size)};
      if (check(planner_.plan_free(ArmId::kStacker, move, &last_goal_)))
        place_X_WT_ = translated(last_goal_, -kUp_W * def_.hover);
      break;
    }
    case BuildPhase::kPlace:
      check(planner_.plan_line(ArmId::kStacker, place_X_WT_, def_.cartesian_speed, "lower the block into its slot", {}));
      break;
    case BuildPhase::kRelease:
      world_.set_suction(ArmId::kStacker, false);
      break;
    case BuildPhase::kRetreat: {
      const Eigen::Isometry3d up = translated(world_.tool_pose(ArmId::kStacker), kUp_W * def_.hover);
      std::set<uint32_t> skip;
      if (!aborting_) skip.insert(held_);
      auto error = planner_.plan_line(ArmId::kStacker, up, def_.cartesian_speed, "rise", skip);
      if (error && error->code != kWaitForOtherArm) {
        // a straight rise can meet a joint limit on the way (the wrist near
        // the end of its turn): a third of it, and home from there
        const Eigen::Isometry3d short_up = translated(world_.tool_pose(ArmId::kStacker), kUp_W * (def_.hover / 3));
        // (and if even that leaves the limits, the way home starts from here)
        const auto short_error = planner_.plan_line(ArmId::kStacker, short_up, def_.cartesian_speed, "rise a little", skip);
        if (!short_error || short_error->code != kWaitForOtherArm) error.reset();
      }
      check(error);
      break;
    }
    case BuildPhase::kSettle:
      break;
    case BuildPhase::kHome:
      check(planner_.plan_home(ArmId::kStacker));
      break;
    case BuildPhase::kDone:
      break;
  }
}

void Build::after_step() {
  if (done()) return;
  const double t = world_.time() - runner_.start();
  switch (phase()) {
    case BuildPhase::kDetect:
      break;
    case BuildPhase::kApproach:
      if (planner_.motion_done(ArmId::kStacker)) enter(BuildPhase::kDescend);
      break;
    case BuildPhase::kDescend:
      if (planner_.motion_done(ArmId::kStacker)) enter(BuildPhase::kGrip);
      break;
    case BuildPhase::kGrip: {
      if (const auto held = world_.held_block(ArmId::kStacker)) {
        held_ = held->index;
        // the block hangs from the cup as the camera saw it
        const Eigen::Vector3d top(current_->pose.x, current_->pose.y, vision_.table_top_z + vision_.block_size.z());
        Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
        X_WB.linear() = Eigen::AngleAxisd(current_->pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        X_WB.translation() = top - kUp_W * (0.5 * vision_.block_size.z());
        X_TB_ = world_.tool_pose(ArmId::kStacker).inverse() * X_WB;
        // the picked block is no longer on the table for the planner
        std::erase_if(seen_, [&](const Seen& s) { return s.view_id == current_->view_id; });
        update_view();
        enter(BuildPhase::kLift);
      } else if (t > def_.grip_timeout) {
        world_.set_suction(ArmId::kStacker, false);
        skip_current("the cup did not grip");
        aborting_ = true;
        enter(BuildPhase::kRetreat);
      }
      break;
    }
    case BuildPhase::kLift:
    case BuildPhase::kCarry:
    case BuildPhase::kPlace:
      if (!world_.held_block(ArmId::kStacker)) {
        fail("dropped", "the block dropped from the cup while " + std::string(to_string(phase())));
        break;
      }
      if (planner_.motion_done(ArmId::kStacker)) enter(static_cast<BuildPhase>(static_cast<int>(phase()) + 1));
      break;
    case BuildPhase::kRelease:
      if (t > def_.release_wait) {
        placed_.push_back({held_, target_slot_});
        ++progress_.placed;
        update_view();
        enter(BuildPhase::kRetreat);
      }
      break;
    case BuildPhase::kRetreat:
      if (planner_.motion_done(ArmId::kStacker)) enter(BuildPhase::kSettle);
      break;
    case BuildPhase::kSettle: {
      bool resting = true;
      for (const auto& [id, slot] : placed_) resting = resting && !world_.block(BlockId{id}).awake;
      if (t < 0.2 || (!resting && t < def_.settle_max)) break;
      if (!placed_.empty()) {
        std::vector<BlockPose> layout;
        std::map<uint32_t, Eigen::Isometry3d> poses;
        for (const auto& [id, slot] : placed_) {
          BlockPose b;
          b.id = id;
          b.level = slot.level;
          b.slot = slot.slot;
          layout.push_back(b);
          poses[id] = world_.block(BlockId{id}).X_WB;
        }
        const FallReport fall = TowerRules(target_, world_.scene(), layout).check_fall(poses);
        if (fall.fallen) {
          fail("fallen", "the tower fell while building: " + fall.reason);
          break;
        }
      }
      if (!aborting_) {
        progress_.block_seconds.push_back(world_.time() - block_start_);
        block_start_ = world_.time();
      }
      aborting_ = false;
      enter(BuildPhase::kDetect);
      break;
    }
    case BuildPhase::kHome:
      if (planner_.motion_done(ArmId::kStacker)) {
        try {
          (void)built_layout();
        } catch (const std::runtime_error& e) {
          fail("out_of_place", e.what());
          break;
        }
        progress_.ok = true;
        progress_.done = true;
        progress_.end_time = world_.time();
        progress_.reason = std::to_string(progress_.placed) + " blocks built into a tower of " +
                           std::to_string(target_.levels) + " levels";
        runner_.end(BuildPhase::kDone);
        progress_.phase = to_string(phase());
      }
      break;
    case BuildPhase::kDone:
      break;
  }
}

std::vector<BlockPose> Build::built_layout() const {
  std::vector<BlockPose> out;
  std::set<std::pair<int, int>> taken;
  const int levels = target_.levels;
  for (const auto& [id, assigned] : placed_) {
    const BlockState b = world_.block(BlockId{id});
    // the nearest slot of the layout to where the block is
    double best = kSlotTolerance;
    std::optional<LevelSlot> at;
    for (int level = 0; level < levels; ++level)
      for (int slot = 0; slot < kBlocksPerLevel; ++slot) {
        const double d = (slots_.slot_pose({level, slot}).translation() - b.X_WB.translation()).norm();
        if (d < best) {
          best = d;
          at = LevelSlot{level, slot};
        }
      }
    if (!at || !taken.insert({at->level, at->slot}).second)
      throw std::runtime_error("block " + std::to_string(id) + " is not in a slot of the tower (placed in level " +
                               std::to_string(assigned.level) + " slot " + std::to_string(assigned.slot) + ")");
    BlockPose p;
    p.id = id;
    p.level = at->level;
    p.slot = at->slot;
    p.X_WB = b.X_WB;
    p.size = b.size;
    out.push_back(p);
  }
  return out;
}

}  // namespace jenga::game
