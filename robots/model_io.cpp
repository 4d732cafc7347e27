#include "robots/model_io.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "robots/json_reader.h"
#include "robots/lie.h"

namespace jenga {

namespace {

using nlohmann::json;

// errors name the file and the field (robots/json_reader.h)
using Reader = JsonReader<ModelError>;

std::vector<Capsule> read_capsules(const Reader& r) {
  std::vector<Capsule> out;
  for (size_t i = 0; i < r.array_size(); ++i) {
    Reader c = r.at(i);
    out.push_back({c.at("a").vec3(), c.at("b").vec3(), c.at("radius").positive()});
  }
  return out;
}

std::vector<VisualShape> read_visuals(const Reader& r) {
  std::vector<VisualShape> out;
  for (size_t i = 0; i < r.array_size(); ++i) {
    Reader v = r.at(i);
    VisualShape s;
    const std::string type = v.at("type").string();
    if (type == "cylinder") {
      s.kind = VisualKind::kCylinder;
      s.a = v.at("a").vec3();
      s.b = v.at("b").vec3();
      s.radius = v.at("radius").positive();
    } else if (type == "box") {
      s.kind = VisualKind::kBox;
      s.a = v.at("center").vec3();
      s.size = v.at("size").vec3();
    } else if (type == "sphere") {
      s.kind = VisualKind::kSphere;
      s.a = v.at("center").vec3();
      s.radius = v.at("radius").positive();
    } else {
      v.at("type").fail("unknown shape type '" + type + "' (cylinder, box, sphere)");
    }
    s.material = v.at("material").string();
    out.push_back(s);
  }
  return out;
}

}  // namespace

ArmModel parse_arm_model(const std::string& text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw ModelError(source + ": not valid JSON: " + e.what());
  }
  const Reader root(doc, source, "");
  ArmModel m;
  m.name = root.at("name").string();
  if (const double format = root.at("format").number(); format != 1.0)
    root.at("format").fail("unsupported format version " + std::to_string(format));

  const Reader joints = root.at("joints");
  if (joints.array_size() != kNumJoints)
    joints.fail("expected " + std::to_string(kNumJoints) + " joints, got " +
                std::to_string(joints.array_size()));
  for (int i = 0; i < kNumJoints; ++i) {
    const Reader j = joints.at(static_cast<size_t>(i));
    m.joint_name[i] = j.at("name").string();
    const Eigen::Vector3d a = j.at("axis").vec3();
    if (std::abs(a.norm() - 1.0) > 1e-9)
      j.at("axis").fail("not a unit vector (norm " + std::to_string(a.norm()) + ")");
    m.joint_axis[i] = a;
    m.joint_point[i] = j.at("point").vec3();
    m.S_s[i] = revolute_screw(a, m.joint_point[i]);
    const Reader l = j.at("limits");
    JointLimits& lim = m.limits[i];
    lim.lower = l.at("lower").number();
    lim.upper = l.at("upper").number();
    if (!(lim.lower < lim.upper)) l.fail("lower must be below upper");
    lim.velocity = l.at("velocity").positive();
    lim.acceleration = l.at("acceleration").positive();
    lim.torque = l.at("torque").positive();
  }

  m.M_seed = root.at("home_tool_seed").pose4x4();
  m.M_flange = root.at("home_flange").pose4x4();

  const Reader links = root.at("links");
  if (links.array_size() != kNumJoints + 1)
    links.fail("expected " + std::to_string(kNumJoints + 1) +
               " links (base + one per joint), got " + std::to_string(links.array_size()));
  for (int i = 0; i <= kNumJoints; ++i) {
    const Reader l = links.at(static_cast<size_t>(i));
    LinkDef& link = m.links[i];
    link.name = l.at("name").string();
    link.mass = l.at("mass").positive();
    link.com = l.at("com").vec3();
    const Reader I = l.at("inertia");
    const double ixx = I.at("ixx").positive(), iyy = I.at("iyy").positive(),
                 izz = I.at("izz").positive();
    const double ixy = I.at("ixy").number(), ixz = I.at("ixz").number(), iyz = I.at("iyz").number();
    link.inertia << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(link.inertia).eigenvalues().minCoeff() <=
        0.0)
      I.fail("not positive definite");
    link.collision = read_capsules(l.at("collision"));
    link.visual = read_visuals(l.at("visual"));
    // link frames sit on their joint's point, base orientation (link 0 at the origin)
    m.M_link[i] = Eigen::Isometry3d::Identity();
    if (i > 0) m.M_link[i].translation() = m.joint_point[i - 1];
  }

  // built-in tool frames: the bare flange, and the seed's M as a flange offset
  ToolDef flange;
  flange.name = "flange";
  ToolDef seed;
  seed.name = "seed";
  seed.X_FT = m.M_flange.inverse() * m.M_seed;
  m.tools = {flange, seed};
  const Reader tools = root.at("tools");
  for (size_t i = 0; i < tools.array_size(); ++i) {
    const Reader t = tools.at(i);
    ToolDef tool;
    tool.name = t.at("name").string();
    if (tool.name == "flange" || tool.name == "seed") t.at("name").fail("reserved tool name");
    tool.mass = t.at("mass").positive();
    tool.X_FT = make_pose(t.at("xyz").vec3(), t.at("rpy").vec3());
    tool.collision = read_capsules(t.at("collision"));
    tool.visual = read_visuals(t.at("visual"));
    m.tools.push_back(tool);
  }
  return m;
}

ArmModel load_arm_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ModelError(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_arm_model(ss.str(), path);
}

std::string asset_path(const std::string& name) {
  if (const char* env = std::getenv("JENGA_ASSETS"); env && *env)
    return (std::filesystem::path(env) / name).string();
  return (std::filesystem::path(JENGA_ASSETS_DIR) / name).string();
}

const ArmModel& default_arm_model() {
  static const ArmModel model = load_arm_model(asset_path("ur3.json"));
  return model;
}

}  // namespace jenga
