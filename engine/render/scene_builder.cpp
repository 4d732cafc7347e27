#include "engine/render/scene_builder.h"

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "robots/kinematics.h"
#include "robots/model_io.h"

namespace jenga {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

bool finite_pose(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

Drawable box(const Eigen::Isometry3d& X_WS, const Eigen::Vector3d& size, const Material& m) {
  Drawable d;
  d.kind = ShapeKind::kBox;
  d.X_WS = X_WS;
  d.size = size;
  d.material = m;
  return d;
}

// a frame whose z axis runs from a to b, centred between them
Eigen::Isometry3d segment_frame(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d d = b - a;
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
  X.translation() = 0.5 * (a + b);
  return X;
}

Drawable cylinder(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W, double radius, const Material& m) {
  Drawable d;
  d.kind = ShapeKind::kCylinder;
  d.X_WS = segment_frame(a_W, b_W);
  d.size = Eigen::Vector3d(2 * radius, 2 * radius, (b_W - a_W).norm());
  d.material = m;
  return d;
}

Drawable sphere(const Eigen::Vector3d& c_W, double radius, const Material& m) {
  Drawable d;
  d.kind = ShapeKind::kSphere;
  d.X_WS.translation() = c_W;
  d.size = Eigen::Vector3d::Constant(2 * radius);
  d.material = m;
  return d;
}

Material plain(const Color& c, float specular, float shininess) {
  Material m;
  m.base_color = c;
  m.specular = specular;
  m.shininess = shininess;
  return m;
}

void add_visuals(const std::vector<VisualShape>& shapes, const Eigen::Isometry3d& X_WL, const Material* override_m,
                 std::vector<Drawable>& out) {
  for (const VisualShape& s : shapes) {
    const Material m = override_m != nullptr ? *override_m : arm_material(s.material);
    switch (s.kind) {
      case VisualKind::kCylinder:
        if ((s.b - s.a).norm() > 0.0) out.push_back(cylinder(X_WL * s.a, X_WL * s.b, s.radius, m));
        break;
      case VisualKind::kBox: {
        Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();
        X_LS.translation() = s.a;
        out.push_back(box(X_WL * X_LS, s.size, m));
        break;
      }
      case VisualKind::kSphere:
        out.push_back(sphere(X_WL * s.a, s.radius, m));
        break;
    }
  }
}

void add_arm(const ArmModel& model, const ArmInput& arm, const std::string& field, const Material* override_m,
             bool casts_shadow, std::vector<Drawable>& out) {
  require(finite_pose(arm.X_WB), field + ".X_WB: must be finite");
  require(arm.q.allFinite(), field + ".q: must be finite");
  const size_t first = out.size();
  std::array<Eigen::Isometry3d, kNumJoints + 2> X_W;  // links 0..6, then the flange
  if (arm.frames_W) {
    X_W = *arm.frames_W;
    for (const auto& X : X_W) require(finite_pose(X), field + ".frames_W: must be finite");
  } else {
    const LinkPoses poses = fk_links(model, arm.q);
    for (int i = 0; i <= kNumJoints; ++i) X_W[i] = arm.X_WB * poses.X_BL[i];
    X_W[kNumJoints + 1] = arm.X_WB * poses.X_BF;
  }
  for (int i = 0; i <= kNumJoints; ++i) add_visuals(model.links[i].visual, X_W[i], override_m, out);
  if (!arm.tool.empty()) {
    const ToolDef* tool = nullptr;
    try {
      tool = &model.tool(arm.tool);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(field + ".tool: " + e.what());
    }
    add_visuals(tool->visual, X_W[kNumJoints + 1], override_m, out);
  }
  for (size_t i = first; i < out.size(); ++i) out[i].casts_shadow = casts_shadow;
}

}  // namespace

Material arm_material(const std::string& name) {
  if (name == "link") return plain(palette::kLink, 0.55f, 48.0f);
  if (name == "joint_cap") return plain(palette::kJointCap, 0.45f, 40.0f);
  if (name == "base_plate") return plain(palette::kBasePlate, 0.3f, 24.0f);
  if (name == "flange") return plain(palette::kFlange, 0.7f, 64.0f);
  if (name == "tool_mount") return plain(palette::kToolMount, 0.3f, 24.0f);
  if (name == "stick") return plain(palette::kStick, 0.35f, 32.0f);
  if (name == "suction_cup") return plain(palette::kSuctionCup, 0.15f, 12.0f);
  return plain(palette::kTool, 0.5f, 48.0f);  // "tool" and anything unnamed: brushed metal
}

RenderScene build_scene(const SceneInput& in) {
  const ArmModel& model = in.model != nullptr ? *in.model : default_arm_model();
  require(in.table_size.allFinite() && (in.table_size.array() > 0).all(), "table_size: must be positive");
  require(std::isfinite(in.table_top_z), "table_top_z: must be finite");
  in.camera.validate();

  RenderScene scene;
  scene.camera = in.camera;
  auto& out = scene.drawables;

  // table: top, and four legs that let it read as furniture from low views
  {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(0, 0, in.table_top_z - 0.5 * in.table_size.z());
    out.push_back(box(X, in.table_size, plain(palette::kTable, 0.12f, 16.0f)));
    // nothing lies under the top to be shadowed, and the top would fill the
    // whole shadow map: it receives shadows but casts none
    out.back().casts_shadow = false;
    if (in.table_legs) {
      constexpr double kLegSide = 0.05, kLegLength = 0.70, kLegInset = 0.06;  // m
      for (int sx : {-1, 1})
        for (int sy : {-1, 1}) {
          Eigen::Isometry3d L = Eigen::Isometry3d::Identity();
          L.translation() = Eigen::Vector3d(sx * (0.5 * in.table_size.x() - kLegInset),
                                            sy * (0.5 * in.table_size.y() - kLegInset),
                                            in.table_top_z - in.table_size.z() - 0.5 * kLegLength);
          out.push_back(box(L, Eigen::Vector3d(kLegSide, kLegSide, kLegLength), plain(palette::kTableLeg, 0.2f, 16.0f)));
          out.back().casts_shadow = false;  // under the top: nothing to shadow
        }
    }
  }
  if (in.pedestal) {
    require(in.pedestal_size.allFinite() && (in.pedestal_size.array() > 0).all(), "pedestal_size: must be positive");
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(in.pedestal_center.x(), in.pedestal_center.y(),
                                      in.table_top_z + 0.5 * in.pedestal_size.z());
    out.push_back(box(X, in.pedestal_size, plain(palette::kPedestal, 0.25f, 24.0f)));
  }

  const std::set<uint32_t> highlighted(in.highlighted.begin(), in.highlighted.end());
  const std::map<uint32_t, Color> colored(in.block_colors.begin(), in.block_colors.end());
  std::set<uint32_t> seen;
  for (size_t i = 0; i < in.blocks.size(); ++i) {
    const BlockInput& b = in.blocks[i];
    const std::string field = "blocks[" + std::to_string(i) + "]";
    require(finite_pose(b.X_WB), field + ".X_WB: must be finite");
    require(b.size.allFinite() && (b.size.array() > 0).all(), field + ".size: must be positive");
    require(seen.insert(b.id).second, field + ".id: duplicate id " + std::to_string(b.id));
    const auto tint = colored.find(b.id);
    Material m = plain(tint == colored.end() ? palette::kWood : tint->second, 0.18f, 20.0f);
    m.wood = true;
    m.grain_seed = b.id;
    Drawable d = box(b.X_WB, b.size, m);
    d.highlight = highlighted.count(b.id) > 0;
    d.pick_id = b.id + kPickBlockBase;
    out.push_back(d);
  }

  for (size_t i = 0; i < in.arms.size(); ++i)
    add_arm(model, in.arms[i], "arms[" + std::to_string(i) + "]", nullptr, true, out);

  // overlays: flat colour, no shadow
  for (size_t i = 0; i < in.spheres.size(); ++i) {
    const SphereOverlay& s = in.spheres[i];
    require(s.center_W.allFinite() && std::isfinite(s.radius) && s.radius > 0,
            "spheres[" + std::to_string(i) + "]: centre must be finite and radius positive");
    Material m = plain(s.color, 0.3f, 32.0f);
    m.alpha = s.alpha;
    Drawable d = sphere(s.center_W, s.radius, m);
    d.casts_shadow = false;
    out.push_back(d);
  }
  for (size_t i = 0; i < in.ghosts.size(); ++i) {
    const GhostArm& g = in.ghosts[i];
    require(g.alpha > 0.0f && g.alpha <= 1.0f, "ghosts[" + std::to_string(i) + "].alpha: must be in (0, 1]");
    Material m = plain(g.tint, 0.4f, 32.0f);
    m.alpha = g.alpha;
    add_arm(model, g.arm, "ghosts[" + std::to_string(i) + "].arm", &m, false, out);
  }
  for (size_t i = 0; i < in.paths.size(); ++i) {
    for (const auto& p : in.paths[i].points_W)
      require(p.allFinite(), "paths[" + std::to_string(i) + "]: points must be finite");
    require(in.paths[i].radius > 0, "paths[" + std::to_string(i) + "].radius: must be positive");
  }
  scene.polylines = in.paths;

  // lights: a warm key from the upper front-left with the shadow, a cool
  // fill from the other side, a faint rim from behind (three-point lighting)
  DirectionalLight key;
  key.towards_light_W = Eigen::Vector3d(0.45, -0.75, 1.25).normalized();
  key.color = Color(1.0f, 0.96f, 0.90f);
  key.intensity = 1.9f;
  key.casts_shadow = true;
  DirectionalLight fill;
  fill.towards_light_W = Eigen::Vector3d(-0.8, -0.2, 0.55).normalized();
  fill.color = Color(0.80f, 0.87f, 1.0f);
  fill.intensity = 0.45f;
  DirectionalLight rim;
  rim.towards_light_W = Eigen::Vector3d(-0.3, 0.9, 0.5).normalized();
  rim.color = Color(1.0f, 1.0f, 1.0f);
  rim.intensity = 0.35f;
  scene.lights = {key, fill, rim};

  // the shadow map covers the table top and what stands on it
  const double hx = 0.5 * in.table_size.x() + 0.05, hy = 0.5 * in.table_size.y() + 0.05;
  scene.shadow_bounds_W = Eigen::AlignedBox3d(Eigen::Vector3d(-hx, -hy, in.table_top_z - in.table_size.z()),
                                              Eigen::Vector3d(hx, hy, in.table_top_z + 0.9));
  return scene;
}

Color background_at(const Background& bg, double v, int height) {
  const float t = static_cast<float>(std::clamp(v / height, 0.0, 1.0));
  return bg.top + t * (bg.bottom - bg.top);
}

}  // namespace jenga
