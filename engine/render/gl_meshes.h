// Unit meshes (box, cylinder, sphere, each of extent 1 centred on the origin)
// drawn instanced: one draw call per shape kind, every instance carrying its
// pose, scale, colour and material. Private to engine/render.
#pragma once

#include <array>
#include <vector>

#include "engine/render/gl.h"
#include "engine/render/render_scene.h"

namespace jenga::gl {

// per-instance data, laid out as vertex attributes 2..9 (see shaders.cpp)
struct Instance {
  float pose[16];  // X_WS, column-major, no scale
  float scale[4];  // size xyz, highlight (0/1)
  float color[4];  // linear rgb, alpha
  float mat[4];    // specular, shininess, flags (1 wood, 2 unlit), grain seed
  float id[4];     // pick id as an RGBA colour (id pass)
};
constexpr float kFlagWood = 1.0f;
constexpr float kFlagUnlit = 2.0f;

Instance make_instance(const Drawable& d);

struct Mesh {
  GLuint vao = 0, vbo = 0, ibo = 0, instances = 0;
  GLsizei index_count = 0;
  // vertex position and normal only, for the fixed-function baseline
  std::vector<float> vertices;  // x y z nx ny nz
  std::vector<unsigned> indices;
};

// builds the three unit meshes in the current context
std::array<Mesh, 3> make_meshes();  // indexed by ShapeKind
std::array<Mesh, 3> make_shadow_meshes();  // the same, coarser, for the shadow pass
void destroy(Mesh& m);
// uploads the instances and draws them
void draw_instanced(const Mesh& m, const std::vector<Instance>& instances);

}  // namespace jenga::gl
