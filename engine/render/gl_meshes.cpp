#include "engine/render/gl_meshes.h"

#include <cmath>
#include <cstddef>

namespace jenga::gl {

namespace {

// 20 sides: a 45 mm link 25 px wide at 720p deviates from a circle by under
// 0.4 px; llvmpipe pays per triangle, and the arms are most of the triangles
constexpr int kCylinderSegments = 20;
constexpr int kSphereStacks = 10, kSphereSlices = 16;
// the shadow map is blurred by PCF over texels of a millimetre or more:
// coarse shapes cast the same soft shadow at a third of the triangles
constexpr int kShadowCylinderSegments = 8;
constexpr int kShadowSphereStacks = 5, kShadowSphereSlices = 8;

struct Builder {
  std::vector<float> v;
  std::vector<unsigned> i;
  unsigned vertex(float x, float y, float z, float nx, float ny, float nz) {
    v.insert(v.end(), {x, y, z, nx, ny, nz});
    return static_cast<unsigned>(v.size() / 6 - 1);
  }
  void quad(unsigned a, unsigned b, unsigned c, unsigned d) { i.insert(i.end(), {a, b, c, a, c, d}); }
};

Builder unit_box() {
  Builder b;
  // each face its own 4 vertices so normals stay flat; counter-clockwise seen from outside
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      float n[3] = {0, 0, 0};
      n[axis] = static_cast<float>(sign);
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      unsigned idx[4];
      const float cu[4] = {-0.5f, 0.5f, 0.5f, -0.5f}, cw[4] = {-0.5f, -0.5f, 0.5f, 0.5f};
      for (int k = 0; k < 4; ++k) {
        float p[3];
        p[axis] = 0.5f * sign;
        p[u] = cu[k];
        p[w] = cw[k] * static_cast<float>(sign);
        idx[k] = b.vertex(p[0], p[1], p[2], n[0], n[1], n[2]);
      }
      b.quad(idx[0], idx[1], idx[2], idx[3]);
    }
  return b;
}

Builder unit_cylinder(int n) {
  Builder b;
  for (int k = 0; k <= n; ++k) {  // side
    const float a = 2.0f * static_cast<float>(M_PI) * k / n, c = std::cos(a), s = std::sin(a);
    b.vertex(0.5f * c, 0.5f * s, -0.5f, c, s, 0);
    b.vertex(0.5f * c, 0.5f * s, 0.5f, c, s, 0);
  }
  for (int k = 0; k < n; ++k) b.quad(2 * k, 2 * k + 2, 2 * k + 3, 2 * k + 1);
  for (int sign : {-1, 1}) {  // caps
    const float z = 0.5f * sign, nz = static_cast<float>(sign);
    const unsigned centre = b.vertex(0, 0, z, 0, 0, nz);
    const unsigned first = centre + 1;
    for (int k = 0; k <= n; ++k) {
      const float a = 2.0f * static_cast<float>(M_PI) * k / n;
      b.vertex(0.5f * std::cos(a), 0.5f * std::sin(a), z, 0, 0, nz);
    }
    for (int k = 0; k < n; ++k) {
      if (sign > 0)
        b.i.insert(b.i.end(), {centre, first + k, first + k + 1});
      else
        b.i.insert(b.i.end(), {centre, first + k + 1, first + k});
    }
  }
  return b;
}

Builder unit_sphere(int stacks, int slices) {
  Builder b;
  for (int st = 0; st <= stacks; ++st) {
    const float phi = static_cast<float>(M_PI) * st / stacks;  // from +z down
    for (int sl = 0; sl <= slices; ++sl) {
      const float th = 2.0f * static_cast<float>(M_PI) * sl / slices;
      const float x = std::sin(phi) * std::cos(th), y = std::sin(phi) * std::sin(th), z = std::cos(phi);
      b.vertex(0.5f * x, 0.5f * y, 0.5f * z, x, y, z);
    }
  }
  const unsigned row = slices + 1;
  for (int st = 0; st < stacks; ++st)
    for (int sl = 0; sl < slices; ++sl) {
      const unsigned a = st * row + sl;
      b.quad(a, a + row, a + row + 1, a + 1);
    }
  return b;
}

Mesh upload(Builder b) {
  Mesh m;
  glGenVertexArrays(1, &m.vao);
  glBindVertexArray(m.vao);
  glGenBuffers(1, &m.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(b.v.size() * sizeof(float)), b.v.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  glGenBuffers(1, &m.ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(b.i.size() * sizeof(unsigned)), b.i.data(),
               GL_STATIC_DRAW);
  m.index_count = static_cast<GLsizei>(b.i.size());
  // the instance attributes: 4 columns of the pose, then 4 vec4s
  glGenBuffers(1, &m.instances);
  glBindBuffer(GL_ARRAY_BUFFER, m.instances);
  for (int k = 0; k < 8; ++k) {
    const GLuint loc = 2 + k;
    glEnableVertexAttribArray(loc);
    glVertexAttribPointer(loc, 4, GL_FLOAT, GL_FALSE, sizeof(Instance), reinterpret_cast<void*>(k * 4 * sizeof(float)));
    glVertexAttribDivisor(loc, 1);
  }
  glBindVertexArray(0);
  m.vertices = std::move(b.v);
  m.indices = std::move(b.i);
  return m;
}

// sRGB component to linear light, the exact piecewise curve
float to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

}  // namespace

Instance make_instance(const Drawable& d) {
  Instance in{};
  const Eigen::Matrix4f X = d.X_WS.matrix().cast<float>();
  for (int k = 0; k < 16; ++k) in.pose[k] = X.data()[k];  // Eigen is column-major, as GL wants
  for (int k = 0; k < 3; ++k) in.scale[k] = static_cast<float>(d.size[k]);
  in.scale[3] = d.highlight ? 1.0f : 0.0f;
  for (int k = 0; k < 3; ++k) in.color[k] = to_linear(d.material.base_color[k]);
  in.color[3] = d.material.alpha;
  in.mat[0] = d.material.specular;
  in.mat[1] = d.material.shininess;
  in.mat[2] = (d.material.wood ? kFlagWood : 0.0f) + (d.material.unlit ? kFlagUnlit : 0.0f);
  in.mat[3] = static_cast<float>(d.material.grain_seed % 65536u);  // exact in a float
  for (int k = 0; k < 4; ++k) in.id[k] = static_cast<float>((d.pick_id >> (8 * k)) & 0xffu) / 255.0f;
  return in;
}

std::array<Mesh, 3> make_meshes() {
  return {upload(unit_box()), upload(unit_cylinder(kCylinderSegments)), upload(unit_sphere(kSphereStacks, kSphereSlices))};
}

std::array<Mesh, 3> make_shadow_meshes() {
  return {upload(unit_box()), upload(unit_cylinder(kShadowCylinderSegments)),
          upload(unit_sphere(kShadowSphereStacks, kShadowSphereSlices))};
}

void destroy(Mesh& m) {
  glDeleteBuffers(1, &m.vbo);
  glDeleteBuffers(1, &m.ibo);
  glDeleteBuffers(1, &m.instances);
  glDeleteVertexArrays(1, &m.vao);
  m = Mesh{};
}

void draw_instanced(const Mesh& m, const std::vector<Instance>& instances) {
  if (instances.empty()) return;
  glBindVertexArray(m.vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.instances);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(instances.size() * sizeof(Instance)), instances.data(),
               GL_STREAM_DRAW);
  glDrawElementsInstanced(GL_TRIANGLES, m.index_count, GL_UNSIGNED_INT, nullptr,
                          static_cast<GLsizei>(instances.size()));
  glBindVertexArray(0);
}

}  // namespace jenga::gl
