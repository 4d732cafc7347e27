// The GL-free description of one picture: shapes with poses, sizes and
// materials, overlays, lights and the camera. build_scene() makes one from a
// SceneInput; the Renderer draws one. Tests read it without any GL.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/render/camera.h"

namespace jenga {

// colours are sRGB components in 0..1, as a designer picks them; the
// renderer linearises them before lighting
using Color = Eigen::Vector3f;

struct Material {
  Color base_color{0.8f, 0.8f, 0.8f};
  float specular = 0.2f;    // strength of the Blinn-Phong highlight, 0..1
  float shininess = 32.0f;  // Blinn-Phong exponent: 8 matte ... 128 polished
  float alpha = 1.0f;       // < 1: translucent (ghosts), drawn after the opaque shapes
  bool wood = false;        // procedural grain on top of base_color
  uint32_t grain_seed = 0;  // per-block variation of the grain and tint
  bool unlit = false;       // overlays: flat colour, no shading or shadow
};

enum class ShapeKind { kBox, kCylinder, kSphere };

// pick ids: 0 is "nothing"; blocks use block id + kPickBlockBase
constexpr uint32_t kPickNone = 0;
constexpr uint32_t kPickBlockBase = 1;

struct Drawable {
  ShapeKind kind = ShapeKind::kBox;
  // shape frame S in the world; the shape is centred on S's origin and, for
  // a cylinder, runs along S's z axis
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  // full extents along S's axes: box (x, y, z), cylinder (2r, 2r, length),
  // sphere (2r, 2r, 2r)
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  Material material;
  bool highlight = false;    // drawn brighter with an emissive tint
  bool casts_shadow = true;  // off for overlays and ghosts
  uint32_t pick_id = kPickNone;
};

// a coloured tube through points, drawn unlit on top of the shaded scene
// (planned tool paths, screw axes)
struct Polyline {
  std::vector<Eigen::Vector3d> points_W;
  double radius = 0.002;  // m
  Color color{1.0f, 0.45f, 0.1f};
  float alpha = 1.0f;
};

struct DirectionalLight {
  Eigen::Vector3d towards_light_W = Eigen::Vector3d::UnitZ();  // unit
  Color color{1.0f, 1.0f, 1.0f};
  float intensity = 1.0f;
  bool casts_shadow = false;  // only the first shadow-casting light has a shadow map
};

struct Background {
  Color top{0.20f, 0.24f, 0.30f};     // sRGB at the top row of the image
  Color bottom{0.62f, 0.66f, 0.71f};  // sRGB at the bottom row
};

// the sRGB background colour the renderer writes at image row v (0 = top)
// of an image `height` rows high, for tests that look at empty pixels
Color background_at(const Background& bg, double v, int height);

struct RenderScene {
  std::vector<Drawable> drawables;
  std::vector<Polyline> polylines;
  std::vector<DirectionalLight> lights;  // [0] is the key light
  Color ambient_sky{0.30f, 0.33f, 0.38f};     // hemisphere ambient from above (linear)
  Color ambient_ground{0.16f, 0.14f, 0.12f};  // and from below
  Background background;
  Camera camera;
  // the box that the key light's shadow map must cover (world, m)
  Eigen::AlignedBox3d shadow_bounds_W{Eigen::Vector3d(-0.65, -0.5, -0.05), Eigen::Vector3d(0.65, 0.5, 0.9)};
};

}  // namespace jenga
