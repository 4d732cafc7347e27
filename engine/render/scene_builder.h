// SceneInput: a plain value saying what is in the world (table, pedestal,
// blocks, arms with their joints, overlays), the one thing the physics'
// WorldSnapshot has to be turned into. build_scene() turns it into the
// drawables, materials and lights of a RenderScene. No GL.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/render/render_scene.h"
#include "robots/arm_model.h"

namespace jenga {

struct BlockInput {
  uint32_t id = 0;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // block centre, x along its length
  Eigen::Vector3d size{0.075, 0.025, 0.015};                // m, full extents
};

struct ArmInput {
  std::string name;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // arm base in the world
  JointVector q = JointVector::Zero();                     // rad
  std::string tool;  // a tool of the model ("stick", "suction") or empty for none
  // when set, the link frames [0..6] and the flange (last) in the world,
  // e.g. the simulated bodies of a physics snapshot, drawn as they are
  // instead of fk(q) from X_WB
  std::optional<std::array<Eigen::Isometry3d, kNumJoints + 2>> frames_W;
};

// a translucent copy of an arm (an IK solution preview)
struct GhostArm {
  ArmInput arm;
  float alpha = 0.35f;
  Color tint{0.35f, 0.75f, 1.0f};
};

struct SphereOverlay {
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  double radius = 0.01;  // m
  Color color{1.0f, 0.3f, 0.3f};
  float alpha = 0.4f;
};

struct SceneInput {
  Eigen::Vector3d table_size{1.2, 0.9, 0.04};  // m
  double table_top_z = 0.0;                    // m
  bool table_legs = true;                      // decoration under the top
  Eigen::Vector3d pedestal_size{0.14, 0.14, 0.06};
  Eigen::Vector2d pedestal_center{0.0, 0.0};
  bool pedestal = true;

  std::vector<BlockInput> blocks;
  std::vector<ArmInput> arms;
  std::vector<uint32_t> highlighted;  // block ids drawn highlighted
  // blocks drawn in another colour than the wood's (the hints' risk colours),
  // keeping the grain
  std::vector<std::pair<uint32_t, Color>> block_colors;

  std::vector<Polyline> paths;  // e.g. a planned tool path
  std::vector<GhostArm> ghosts;
  std::vector<SphereOverlay> spheres;  // e.g. the planner's collision spheres

  Camera camera;
  const ArmModel* model = nullptr;  // nullptr: default_arm_model()
};

// throws std::invalid_argument naming the field (e.g. "blocks[3].size")
// for non-finite poses, non-positive sizes, a wrong tool name or duplicate ids
RenderScene build_scene(const SceneInput& input);

// the colour set of the scene, shared with tests and the vision sensor
namespace palette {
inline const Color kWood{0.86f, 0.67f, 0.44f};        // light maple, Jenga
inline const Color kTable{0.36f, 0.39f, 0.42f};       // neutral grey-blue lab top
inline const Color kTableLeg{0.22f, 0.23f, 0.25f};
inline const Color kPedestal{0.30f, 0.31f, 0.33f};
inline const Color kLink{0.80f, 0.82f, 0.84f};        // UR light grey
inline const Color kJointCap{0.16f, 0.42f, 0.78f};    // UR blue
inline const Color kBasePlate{0.28f, 0.29f, 0.31f};
inline const Color kFlange{0.55f, 0.56f, 0.58f};
inline const Color kToolMount{0.25f, 0.26f, 0.28f};
inline const Color kStick{0.93f, 0.93f, 0.90f};
inline const Color kSuctionCup{0.12f, 0.12f, 0.13f};
inline const Color kTool{0.62f, 0.64f, 0.67f};
inline const Color kHighlight{1.0f, 0.78f, 0.25f};
// the hints' risk colours (issue 20): wood tinted, so that the grain still reads
inline const Color kHintClean{0.45f, 0.78f, 0.36f};
inline const Color kHintRisky{0.98f, 0.66f, 0.18f};
inline const Color kHintFalls{0.90f, 0.28f, 0.22f};
inline const Color kHintFailed{0.58f, 0.60f, 0.66f};
}  // namespace palette

// the material of an ArmModel visual's material name ("link", "joint_cap", ...)
Material arm_material(const std::string& name);

}  // namespace jenga
