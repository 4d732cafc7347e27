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
  // the shadow map, and the id pass's and the baseline's targets
  gl::RenderTargets targets;
  std::vector<uint8_t> pixels;  // the id pass's and the baseline's read-back
  std::vector<uint8_t> aa_scratch;
  RenderTimings timings;
  // the instance lists of one frame, kept to reuse their memory
  // by variant, then by shape kind
  std::map<int, std::array<std::vector<gl::Instance>, 3>> opaque, translucent;
  std::array<std::vector<gl::Instance>, 3> casters;
  // what the shadow map holds: the casters and light it was drawn from
  // (a frame whose casters did not move reuses it; llvmpipe's depth pass is
  // about a millisecond). One map for every canvas: it does not depend on the camera
  std::array<std::vector<gl::Instance>, 3> map_casters;
  Mat4f map_light_vp = Mat4f::Zero();
  bool map_valid = false;
  // the frame being drawn: its view's key (camera, lights, background,
  // overlays) and every drawable's instance in scene order, the shape kinds,
  // and per drawable the pixels its shape covers and those it can change (the
  // shape, and its shadow down to the shadow bounds' floor)
  std::vector<float> frame_key;
  std::vector<gl::Instance> drawn;
  std::vector<uint8_t> drawn_kinds;  // shape kind | 4 if it casts
  std::vector<PixelRect> covers, reach;
  // one view's picture, kept between frames. What `pixels` shows when valid:
  // the key, instances, kinds and reach of the frame that drew it. The same
  // key and instances are not drawn again (an idle game, a paused export);
  // the same key with some instances changed draws again only the pixels
  // those can reach (partial_redraw)
  struct Canvas {
    gl::RenderTargets targets;  // the colour targets (no shadow map, no id pass)
    std::vector<uint8_t> pixels;
    // the read-back before anti-aliasing (pixels is it after), kept whole so
    // that a partial frame's anti-aliasing reads the pixels around its rectangles
    std::vector<uint8_t> raw;
    std::vector<float> frame_key;
    std::vector<gl::Instance> drawn;
    std::vector<uint8_t> drawn_kinds;
    std::vector<PixelRect> reach;
    Mat4f light_vp = Mat4f::Zero();
    bool valid = false;
    uint64_t last_used = 0;  // the frame count when it was last drawn
  };
  std::map<uint64_t, Canvas> canvases;
  uint64_t frames = 0;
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
  // reach, now or in the canvas' last frame; none when nothing visible changed
  std::vector<PixelRect> changed_rects(const Canvas& last) const;
  // the canvas of that id, made (and the least recently drawn one dropped
  // beyond options.max_canvases) if it is new
  Canvas& canvas(uint64_t id);
  GLuint lit_program(int variant);
  void set_lit_uniforms(GLuint prog, const RenderScene& scene, const Mat4f& light_vp);
  void shadow_pass(const RenderScene& scene, const Mat4f& light_vp);
  void shaded_pass(const RenderScene& scene, const Mat4f& light_vp, GLuint fbo);
  void read_back(GLuint fbo, int w, int h);
  void read_back_rect(GLuint fbo, int w, const PixelRect& r, std::vector<uint8_t>& into);
  void make_frame_key(const RenderScene& scene);
};

}  // namespace jenga
