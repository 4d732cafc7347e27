// The renderer's GL state, shared by its passes (renderer.cpp, the shaded
// and id passes; renderer_baseline.cpp, the fixed-function anchor).
#pragma once

#include <array>
#include <map>
#include <vector>

#include "engine/render/gl.h"
#include "engine/render/gl_meshes.h"
#include "engine/render/render_targets.h"
#include "engine/render/renderer.h"

namespace jenga {

using Mat4f = Eigen::Matrix4f;

// the lit shader variant of a shape: bit 0 wood, bit 1 shadows, bit 2 unlit,
// bits 4.. the number of lights
constexpr int kVariantWood = 1, kVariantShadows = 2, kVariantUnlit = 4, kVariantLightShift = 4;

inline void set_mat4(GLuint prog, const char* name, const Mat4f& m) {
  glUniformMatrix4fv(glGetUniformLocation(prog, name), 1, GL_FALSE, m.data());
}

struct Renderer::Impl {
  RenderOptions options;
  OSMesaContext ctx = nullptr;
  std::vector<uint8_t> dummy;  // OSMesa wants a default buffer; we draw into FBOs
  GLuint depth = 0, id = 0, background = 0, empty_vao = 0;
  // the lit program per variant (see lit_variant), compiled on first use
  std::map<int, GLuint> lit;
  std::array<gl::Mesh, 3> meshes, shadow_meshes;
  gl::RenderTargets targets;
  std::vector<uint8_t> pixels;
  std::vector<uint8_t> aa_scratch;
  RenderTimings timings;
  // the instance lists of one frame, kept to reuse their memory
  // by variant, then by shape kind
  std::map<int, std::array<std::vector<gl::Instance>, 3>> opaque, translucent;
  std::array<std::vector<gl::Instance>, 3> casters;
  // what the shadow map holds: the casters and light it was drawn from
  // (a frame whose casters did not move reuses it; llvmpipe's depth pass is
  // about a millisecond)
  std::array<std::vector<gl::Instance>, 3> map_casters;
  Mat4f map_light_vp = Mat4f::Zero();
  bool map_valid = false;
  // what `pixels` shows when frame_valid: a frame of the same key (camera,
  // lights, every instance) is not drawn again (an idle game, a paused export)
  std::vector<float> frame_key, last_frame_key;
  bool frame_valid = false;
  Eigen::AlignedBox3d caster_bounds;  // world box around every shadow caster
  double shadow_texel_m = 0.002;      // world size of a shadow-map texel

  void make_current() {
    if (!OSMesaMakeCurrent(ctx, dummy.data(), GL_UNSIGNED_BYTE, 4, 4))
      throw std::runtime_error("OSMesaMakeCurrent failed");
  }
  void sort_instances(const RenderScene& scene);
  GLuint lit_program(int variant);
  void set_lit_uniforms(GLuint prog, const RenderScene& scene, const Mat4f& light_vp);
  void shadow_pass(const RenderScene& scene, const Mat4f& light_vp);
  void shaded_pass(const RenderScene& scene, const Mat4f& light_vp);
  void read_back(GLuint fbo, int w, int h);
  void make_frame_key(const RenderScene& scene);
};

}  // namespace jenga
