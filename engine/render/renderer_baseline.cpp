// The benchmark's anchor: the same scene in plain fixed-function GL (one
// light, per-vertex lighting, no shadows, no AA), as DESIGN.md's measurement.
#include "engine/render/renderer_impl.h"

namespace jenga {

FrameView Renderer::render_baseline_frame(const RenderScene& scene) {
  Impl& m = *impl_;
  scene.camera.validate();
  m.make_current();
  const Camera& cam = scene.camera;
  const int w = cam.width, h = cam.height;
  m.targets.ensure_id_size(w, h);
  glBindFramebuffer(GL_FRAMEBUFFER, m.targets.id_fbo);
  glViewport(0, 0, w, h);
  glUseProgram(0);
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  glClearColor(scene.background.top.x(), scene.background.top.y(), scene.background.top.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glEnable(GL_NORMALIZE);  // the shapes are scaled
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);

  glMatrixMode(GL_PROJECTION);
  const Mat4f P = cam.projection_gl().cast<float>();
  glLoadMatrixf(P.data());
  glMatrixMode(GL_MODELVIEW);
  const Mat4f V = cam.view_gl().cast<float>();
  glLoadMatrixf(V.data());
  if (!scene.lights.empty()) {
    const Eigen::Vector3d& l = scene.lights[0].towards_light_W;
    const float pos[4] = {static_cast<float>(l.x()), static_cast<float>(l.y()), static_cast<float>(l.z()), 0.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, pos);  // transformed by the view now on the stack
  }
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  for (const Drawable& d : scene.drawables) {
    const gl::Mesh& mesh = m.meshes[static_cast<int>(d.kind)];
    glVertexPointer(3, GL_FLOAT, 6 * sizeof(float), mesh.vertices.data());
    glNormalPointer(GL_FLOAT, 6 * sizeof(float), mesh.vertices.data() + 3);
    glColor3f(d.material.base_color.x(), d.material.base_color.y(), d.material.base_color.z());
    glPushMatrix();
    const Mat4f X = d.X_WS.matrix().cast<float>();
    glMultMatrixf(X.data());
    glScaled(d.size.x(), d.size.y(), d.size.z());
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.indices.size()), GL_UNSIGNED_INT, mesh.indices.data());
    glPopMatrix();
  }
  glDisableClientState(GL_VERTEX_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisable(GL_LIGHTING);
  glDisable(GL_COLOR_MATERIAL);
  glDisable(GL_NORMALIZE);
  m.read_back(m.targets.id_fbo, w, h);
  gl::check("render_baseline_frame");
  return {w, h, m.pixels.data()};
}

}  // namespace jenga
