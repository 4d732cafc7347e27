#include "engine/physics/scene_def.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "robots/json_reader.h"
#include "robots/lie.h"
#include "robots/model_io.h"

namespace jenga {

namespace {

// errors name the file and the field (robots/json_reader.h)
using SceneReader = JsonReader<SceneError>;

ContactDef read_contact(const SceneReader& r, ContactDef c) {
  r.read_non_negative("mu", c.mu);
  r.read_non_negative("bounce", c.bounce);
  if (c.bounce > 1.0) r.at("bounce").fail("must be in [0, 1]");
  r.read_positive("soft_erp", c.soft_erp);
  if (c.soft_erp > 1.0) r.at("soft_erp").fail("must be in (0, 1]");
  r.read_non_negative("soft_cfm", c.soft_cfm);
  return c;
}

PhysicsDef read_physics(const SceneReader& r) {
  PhysicsDef p;
  r.read_positive("dt", p.dt);
  if (p.dt > 0.02) r.at("dt").fail("must be at most 0.02 s for a stable tower");
  r.read_int("iterations", p.iterations, 1, 1000);
  r.read_positive("sor_w", p.sor_w);
  if (p.sor_w >= 2.0) r.at("sor_w").fail("must be in (0, 2)");
  r.read_non_negative("gravity", p.gravity);
  r.read_positive("erp", p.erp);
  if (p.erp > 1.0) r.at("erp").fail("must be in (0, 1]");
  r.read_non_negative("cfm", p.cfm);
  r.read_int("max_contacts", p.max_contacts, 1, 16);
  r.read_non_negative("surface_layer", p.surface_layer);
  r.read_positive("max_correcting_vel", p.max_correcting_vel);
  if (r.has("contacts")) {
    const SceneReader c = r.at("contacts");
    if (c.has("block_block")) p.block_block = read_contact(c.at("block_block"), p.block_block);
    if (c.has("block_table")) p.block_table = read_contact(c.at("block_table"), p.block_table);
    if (c.has("tool_block")) p.tool_block = read_contact(c.at("tool_block"), p.tool_block);
    if (c.has("arm_any")) p.arm_any = read_contact(c.at("arm_any"), p.arm_any);
  }
  if (r.has("sleep")) {
    const SceneReader s = r.at("sleep");
    s.read_non_negative("linear", p.sleep_linear);
    s.read_non_negative("angular", p.sleep_angular);
    s.read_non_negative("distance", p.sleep_distance);
    s.read_non_negative("angle", p.sleep_angle);
    s.read_int("steps", p.sleep_steps, 1, 100000);
    s.read_int("arm_steps", p.arm_sleep_steps, 1, 100000);
    s.read_int("wake_ring", p.wake_ring, 0, 1000);
    s.read_non_negative("wake_speed", p.wake_speed);
  }
  if (r.has("guard")) {
    const SceneReader g = r.at("guard");
    g.read_positive("max_speed", p.guard_max_speed);
    g.read_positive("max_distance", p.guard_max_distance);
    g.read_int("snapshot_every", p.guard_snapshot_every, 1, 1000000);
  }
  r.read_non_negative("settle_max_time", p.settle_max_time);
  return p;
}

TowerDef read_tower(const SceneReader& r) {
  TowerDef t;
  r.read_int("levels", t.levels, 0, 1000);
  if (r.has("block")) {
    const SceneReader b = r.at("block");
    b.read_positive("length", t.length);
    b.read_positive("width", t.width);
    b.read_positive("height", t.height);
    b.read_positive("mass", t.mass);
  }
  if (r.has("tolerance")) {
    const SceneReader tol = r.at("tolerance");
    tol.read_non_negative("height", t.height_tolerance);
    tol.read_non_negative("width", t.width_tolerance);
    tol.read_non_negative("lateral_gap", t.lateral_gap);
  }
  if (r.has("seed")) t.seed = static_cast<uint64_t>(r.at("seed").integer(0, 2147483647));
  return t;
}

ArmDef read_arm(const SceneReader& r) {
  ArmDef a;
  a.name = r.at("name").string();
  a.tool = r.at("tool").string();
  const SceneReader base = r.at("base");
  const Eigen::Vector3d xyz = base.at("xyz").vector(3);
  const Eigen::Vector3d rpy = base.at("rpy").vector(3);
  a.X_WB = make_pose(xyz, rpy);
  if (r.has("q_home")) a.q_home = r.at("q_home").vector(kNumJoints);
  return a;
}

void check_finite(double v, const std::string& field) {
  if (!std::isfinite(v)) throw SceneError(field + ": not a finite number");
}
void check_positive(double v, const std::string& field) {
  check_finite(v, field);
  if (!(v > 0.0)) throw SceneError(field + ": must be positive (got " + std::to_string(v) + ")");
}
void check_non_negative(double v, const std::string& field) {
  check_finite(v, field);
  if (v < 0.0) throw SceneError(field + ": must not be negative (got " + std::to_string(v) + ")");
}

// the level pitch: the distance between neighbouring slot centres
double slot_pitch(const TowerDef& t) {
  return t.width + t.lateral_gap;
}

// shared by both layouts: the pose of slot `slot` of `level` with its centre at z
Eigen::Isometry3d slot_pose(const TowerDef& t, const SceneDef& s, int level, int slot, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const double offset = (slot - 1) * slot_pitch(t);
  if (level % 2 == 0) {
    // long axis along world x, slots along y
    X.translation() << s.pedestal_center.x(), s.pedestal_center.y() + offset, z;
  } else {
    // long axis along world y: rotate the block frame by +90 degrees about z
    X.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X.translation() << s.pedestal_center.x() + offset, s.pedestal_center.y(), z;
  }
  return X;
}

}  // namespace

void validate_tower(const TowerDef& t, const SceneDef& s) {
  if (t.levels < 0)
    throw SceneError("tower.levels: must not be negative (got " + std::to_string(t.levels) + ")");
  if (t.levels > s.max_levels)
    throw SceneError("tower.levels: " + std::to_string(t.levels) +
                     " levels do not fit the scene (max_levels " + std::to_string(s.max_levels) +
                     ", the arms' reach)");
  check_positive(t.length, "tower.length");
  check_positive(t.width, "tower.width");
  check_positive(t.height, "tower.height");
  check_positive(t.mass, "tower.mass");
  check_non_negative(t.height_tolerance, "tower.height_tolerance");
  check_non_negative(t.width_tolerance, "tower.width_tolerance");
  check_non_negative(t.lateral_gap, "tower.lateral_gap");
  if (t.height_tolerance >= 0.5 * t.height)
    throw SceneError("tower.height_tolerance: must be below half the block height");
  if (t.width_tolerance > t.lateral_gap)
    throw SceneError(
        "tower.width_tolerance: exceeds tower.lateral_gap, blocks would start interpenetrating");
  // a level is three blocks side by side, crossed by the next level's blocks
  const double footprint = std::max(t.length, kBlocksPerLevel * slot_pitch(t) + t.width_tolerance);
  // the level above must reach past the centre lines of the edge blocks to rest on them
  if (0.5 * t.length <= slot_pitch(t))
    throw SceneError("tower.length: too short to bridge the edge blocks of the level below");
  if (footprint > s.pedestal_size.x() || footprint > s.pedestal_size.y())
    throw SceneError("tower.length: the tower footprint (" + std::to_string(footprint) +
                     " m) does not fit on the pedestal (" + std::to_string(s.pedestal_size.x()) +
                     " x " + std::to_string(s.pedestal_size.y()) + " m)");
}

double block_mass(const TowerDef& t, const Eigen::Vector3d& size) {
  return t.mass * size.prod() / (t.length * t.width * t.height);
}

std::vector<BlockPose> nominal_tower_layout(const TowerDef& t, const SceneDef& s) {
  validate_tower(t, s);
  std::vector<BlockPose> out;
  out.reserve(static_cast<size_t>(t.levels * kBlocksPerLevel));
  for (int level = 0; level < t.levels; ++level) {
    const double z = s.pedestal_top_z() + (level + 0.5) * t.height;
    for (int slot = 0; slot < kBlocksPerLevel; ++slot) {
      BlockPose b;
      b.id = static_cast<uint32_t>(level * kBlocksPerLevel + slot);
      b.level = level;
      b.slot = slot;
      b.X_WB = slot_pose(t, s, level, slot, z);
      b.size = {t.length, t.width, t.height};
      out.push_back(b);
    }
  }
  return out;
}

std::vector<BlockPose> toleranced_tower_layout(const TowerDef& t, const SceneDef& s) {
  validate_tower(t, s);
  std::mt19937_64 rng(t.seed);
  // uniform in [-1, 1), drawn in a fixed order: height then width, block by block
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<BlockPose> out;
  out.reserve(static_cast<size_t>(t.levels * kBlocksPerLevel));
  double z_bottom = s.pedestal_top_z();
  for (int level = 0; level < t.levels; ++level) {
    double level_top = z_bottom;
    for (int slot = 0; slot < kBlocksPerLevel; ++slot) {
      BlockPose b;
      b.id = static_cast<uint32_t>(level * kBlocksPerLevel + slot);
      b.level = level;
      b.slot = slot;
      const double h = t.height + t.height_tolerance * unit(rng);
      const double w = t.width + t.width_tolerance * unit(rng);
      b.size = {t.length, w, h};
      // every block rests on the level below; the next level rests on the tallest
      b.X_WB = slot_pose(t, s, level, slot, z_bottom + 0.5 * h);
      level_top = std::max(level_top, z_bottom + h);
      out.push_back(b);
    }
    z_bottom = level_top;
  }
  return out;
}

SceneDef parse_scene_def(const std::string& text, const std::string& source) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw SceneError(source + ": not valid JSON: " + e.what());
  }
  const SceneReader root(doc, source, "");
  if (root.at("format").number() != 1.0) root.at("format").fail("unsupported format version");
  SceneDef s;
  const SceneReader table = root.at("table");
  s.table_size = table.at("size").vector(3);
  for (int i = 0; i < 3; ++i)
    if (!(s.table_size[i] > 0.0)) table.at("size").fail("every extent must be positive");
  s.table_top_z = table.at("top_z").number();
  const SceneReader ped = root.at("pedestal");
  s.pedestal_size = ped.at("size").vector(3);
  for (int i = 0; i < 3; ++i)
    if (!(s.pedestal_size[i] > 0.0)) ped.at("size").fail("every extent must be positive");
  s.pedestal_center = ped.at("center").vector(2);
  for (int i = 0; i < 2; ++i)
    if (std::abs(s.pedestal_center[i]) + 0.5 * s.pedestal_size[i] > 0.5 * s.table_size[i])
      ped.at("center").fail("the pedestal does not lie on the table");
  const SceneReader tower = root.at("tower");
  tower.read_int("max_levels", s.max_levels, 1, 1000);
  s.tower = read_tower(tower);
  try {
    validate_tower(s.tower, s);
  } catch (const SceneError& e) {
    throw SceneError(source + ": " + e.what());
  }
  const SceneReader arms = root.at("arms");
  if (arms.array_size() != 2) arms.fail("expected two arms (pusher, stacker)");
  for (size_t i = 0; i < 2; ++i) s.arms.push_back(read_arm(arms.at(i)));
  if (s.arms[0].name != "pusher")
    arms.at(size_t{0}).at("name").fail("the first arm must be the pusher");
  if (s.arms[1].name != "stacker") arms.at(1).at("name").fail("the second arm must be the stacker");
  if (root.has("physics")) s.physics = read_physics(root.at("physics"));
  if (root.has("servo")) {
    const SceneReader r = root.at("servo");
    r.read_positive("kp", s.servo.kp);
    r.read_non_negative("ki", s.servo.ki);
    r.read_positive("integral_limit", s.servo.integral_limit);
    r.read_positive("torque_scale", s.servo.torque_scale);
  }
  if (root.has("suction")) {
    const SceneReader r = root.at("suction");
    r.read_positive("hold_force", s.suction.hold_force);
    r.read_positive("engage_distance", s.suction.engage_distance);
    r.read_non_negative("grip_stiffness", s.suction.grip_stiffness);
    r.read_non_negative("grip_damping", s.suction.grip_damping);
  }
  return s;
}

SceneDef load_scene_def(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene_def(ss.str(), path);
}

SceneDef default_scene_def() {
  return load_scene_def(asset_path("scene.json"));
}

}  // namespace jenga
