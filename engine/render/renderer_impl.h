// The renderer's GL state, shared by its passes (renderer.cpp, the shaded
// and id passes; renderer_baseline.cpp, the fixed-function anchor).
#pragma once

#include <algorithm>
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

// a rectangle of window pixels, GL's way up: columns [x0, x1), rows [y0, y1)
// counted from the bottom
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  long area() const { return empty() ? 0 : static_cast<long>(x1 - x0) * (y1 - y0); }
  bool meets(const PixelRect& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  PixelRect joined(const PixelRect& o) const {
    if (empty()) return o;
    if (o.empty()) return *this;
    return {std::min(x0, o.x0), std::min(y0, o.y0), std::max(x1, o.x1), std::max(y1, o.y1)};
  }
};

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
  // what `pixels` shows when frame_valid: the view's key (camera, lights,
  // background, overlays) and every drawable's instance in scene order. The
  // same key and instances are not drawn again (an idle game, a paused
  // export); the same key with some instances changed draws again only the
  // pixels those can reach (partial_redraw)
  std::vector<float> frame_key, last_frame_key;
  std::vector<gl::Instance> drawn, last_drawn;
  std::vector<uint8_t> drawn_kinds, last_drawn_kinds;  // shape kind | 4 if it casts
  // per drawable, in scene order: the pixels its shape covers, and those it
  // can change (the shape, and its shadow down to the shadow bounds' floor)
  std::vector<PixelRect> covers, reach, last_reach;
  Mat4f frame_light_vp = Mat4f::Zero();
  bool frame_valid = false;
  // the read-back before anti-aliasing (pixels is it after), kept whole so
  // that a partial frame's anti-aliasing reads the pixels around its rectangles
  std::vector<uint8_t> raw;
  std::vector<uint8_t> aa_piece;
  Eigen::AlignedBox3d caster_bounds;  // world box around every shadow caster
  double shadow_texel_m = 0.002;      // world size of a shadow-map texel

  void make_current() {
    if (!OSMesaMakeCurrent(ctx, dummy.data(), GL_UNSIGNED_BYTE, 4, 4))
      throw std::runtime_error("OSMesaMakeCurrent failed");
  }
  // the instance lists of the frame; with `clip`, only the drawables whose
  // shape meets it (the casters are all of them either way)
  void sort_instances(const RenderScene& scene, const PixelRect* clip = nullptr);
  // covers and reach of every drawable for this camera and light
  void measure_reach(const RenderScene& scene, double texel_m);
  // the rectangles (at most two) that hold every pixel a changed drawable can
  // reach, then or now; none when nothing visible changed
  std::vector<PixelRect> changed_rects() const;
  GLuint lit_program(int variant);
  void set_lit_uniforms(GLuint prog, const RenderScene& scene, const Mat4f& light_vp);
  void shadow_pass(const RenderScene& scene, const Mat4f& light_vp);
  void shaded_pass(const RenderScene& scene, const Mat4f& light_vp);
  void read_back(GLuint fbo, int w, int h);
  void read_back_rect(GLuint fbo, int w, const PixelRect& r, std::vector<uint8_t>& into);
  void make_frame_key(const RenderScene& scene);
};

}  // namespace jenga
