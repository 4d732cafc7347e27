#include "engine/render/render_targets.h"

#include <stdexcept>
#include <string>

namespace jenga::gl {

namespace {

GLuint renderbuffer(GLenum format, int w, int h, int samples) {
  GLuint rb = 0;
  glGenRenderbuffers(1, &rb);
  glBindRenderbuffer(GL_RENDERBUFFER, rb);
  if (samples > 1)
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
  else
    glRenderbufferStorage(GL_RENDERBUFFER, format, w, h);
  return rb;
}

GLuint framebuffer(GLuint color, GLuint depth, const char* what) {
  GLuint fbo = 0;
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error(std::string("framebuffer ") + what + " incomplete: 0x" + std::to_string(status));
  return fbo;
}

}  // namespace

void RenderTargets::create_shadow(int size) {
  glGenTextures(1, &shadow_tex);
  glBindTexture(GL_TEXTURE_2D, shadow_tex);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT16, size, size, 0, GL_DEPTH_COMPONENT, GL_UNSIGNED_SHORT, nullptr);
  // linear filtering of a compare texture gives 2x2 bilinear PCF for free
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  glGenFramebuffers(1, &shadow_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_tex, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("shadow framebuffer incomplete");
}

void RenderTargets::ensure_size(int w, int h, int msaa_samples) {
  if (w == width && h == height && msaa_samples == samples) return;
  destroy_sized();
  width = w;
  height = h;
  samples = msaa_samples;
  resolve_rb = renderbuffer(GL_RGBA8, w, h, 0);
  resolve_depth_rb = renderbuffer(GL_DEPTH_COMPONENT24, w, h, 0);
  resolve_fbo = framebuffer(resolve_rb, resolve_depth_rb, "resolve");
  if (samples > 1) {
    color_rb = renderbuffer(GL_RGBA8, w, h, samples);
    depth_rb = renderbuffer(GL_DEPTH_COMPONENT24, w, h, samples);
    color_fbo = framebuffer(color_rb, depth_rb, "msaa");
  } else {
    color_fbo = resolve_fbo;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void RenderTargets::ensure_id_size(int w, int h) {
  if (w == id_width && h == id_height) return;
  destroy_id();
  id_width = w;
  id_height = h;
  id_rb = renderbuffer(GL_RGBA8, w, h, 0);
  id_depth_rb = renderbuffer(GL_DEPTH_COMPONENT24, w, h, 0);
  id_fbo = framebuffer(id_rb, id_depth_rb, "id");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void RenderTargets::destroy_sized() {
  if (color_fbo != resolve_fbo && color_fbo != 0) glDeleteFramebuffers(1, &color_fbo);
  if (resolve_fbo != 0) glDeleteFramebuffers(1, &resolve_fbo);
  for (GLuint* r : {&color_rb, &depth_rb, &resolve_rb, &resolve_depth_rb})
    if (*r != 0) glDeleteRenderbuffers(1, r);
  color_fbo = color_rb = depth_rb = resolve_fbo = resolve_rb = resolve_depth_rb = 0;
  width = height = 0;
  samples = -1;
}

void RenderTargets::destroy_id() {
  if (id_fbo != 0) glDeleteFramebuffers(1, &id_fbo);
  for (GLuint* r : {&id_rb, &id_depth_rb})
    if (*r != 0) glDeleteRenderbuffers(1, r);
  id_fbo = id_rb = id_depth_rb = 0;
  id_width = id_height = 0;
}

void RenderTargets::destroy() {
  destroy_sized();
  destroy_id();
  if (shadow_fbo != 0) glDeleteFramebuffers(1, &shadow_fbo);
  if (shadow_tex != 0) glDeleteTextures(1, &shadow_tex);
  shadow_fbo = shadow_tex = 0;
}

}  // namespace jenga::gl
