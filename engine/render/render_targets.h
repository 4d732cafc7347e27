// Offscreen framebuffers of the renderer: the multisampled colour target, its
// single-sample resolve, the id target and the shadow map. Private.
#pragma once

#include "engine/render/gl.h"

namespace jenga::gl {

struct RenderTargets {
  int width = 0, height = 0, samples = -1;  // of the shaded pass' targets
  int id_width = 0, id_height = 0;
  // shaded pass: multisampled colour + depth (== resolve when samples <= 1)
  GLuint color_fbo = 0, color_rb = 0, depth_rb = 0;
  GLuint resolve_fbo = 0, resolve_rb = 0, resolve_depth_rb = 0;
  // id pass and the baseline: single-sample colour + depth
  GLuint id_fbo = 0, id_rb = 0, id_depth_rb = 0;
  // the key light's depth texture, compared in hardware (sampler2DShadow)
  GLuint shadow_fbo = 0, shadow_tex = 0;

  void create_shadow(int size);
  // (re)allocates the shaded pass' targets when the size or samples change
  void ensure_size(int w, int h, int msaa_samples);
  // (re)allocates the id targets when the size changes
  void ensure_id_size(int w, int h);
  void destroy();

 private:
  void destroy_sized();
  void destroy_id();
};

}  // namespace jenga::gl
