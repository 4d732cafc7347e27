#include "engine/render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <stdexcept>

#include "engine/render/post_aa.h"
#include "engine/render/renderer_impl.h"
#include "engine/render/shaders.h"

namespace jenga {

namespace {

float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

// world -> light clip space for an orthographic key light: across the light
// it covers the casters (shadows fall straight behind them along the light),
// along it everything in `bounds`, so the map's texels go where shadows are
Mat4f light_viewproj(const DirectionalLight& light, const Eigen::AlignedBox3d& casters, const Eigen::AlignedBox3d& bounds,
                     int map_size, double* texel_m) {
  const Eigen::Vector3d z = light.towards_light_W.normalized();
  const Eigen::Vector3d helper = std::abs(z.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = helper.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R_LW;  // rows: the light frame's axes in world coordinates
  R_LW.row(0) = x;
  R_LW.row(1) = y;
  R_LW.row(2) = z;
  Eigen::AlignedBox3d b_L, c_L;
  for (int k = 0; k < 8; ++k) {
    b_L.extend(R_LW * bounds.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
    c_L.extend(R_LW * casters.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
  }
  // a margin of empty texels: clamped look-ups outside the casters read "lit"
  constexpr double kMargin = 0.03;  // m
  Eigen::Vector3d lo = c_L.min(), hi = c_L.max();
  lo.head<2>().array() -= kMargin;
  hi.head<2>().array() += kMargin;
  lo.z() = std::min(b_L.min().z(), c_L.min().z());
  hi.z() = std::max(b_L.max().z(), c_L.max().z()) + kMargin;
  // outwards to a 5 cm grid of the light frame: the map stays put while the
  // casters move inside it, so what did not move shadows the same texels to
  // the bit (a partial redraw relies on it) and no shadow edge crawls
  constexpr double kSnap = 0.05;  // m
  for (int i = 0; i < 3; ++i) {
    lo[i] = std::floor(lo[i] / kSnap) * kSnap;
    hi[i] = std::ceil(hi[i] / kSnap) * kSnap;
  }
  if (texel_m != nullptr) *texel_m = std::max(hi.x() - lo.x(), hi.y() - lo.y()) / map_size;
  // GL orthographic: eye looks down -z, so near/far are -hi.z / -lo.z
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  P(0, 0) = 2.0 / (hi.x() - lo.x());
  P(0, 3) = -(hi.x() + lo.x()) / (hi.x() - lo.x());
  P(1, 1) = 2.0 / (hi.y() - lo.y());
  P(1, 3) = -(hi.y() + lo.y()) / (hi.y() - lo.y());
  P(2, 2) = 2.0 / (hi.z() - lo.z());  // eye z = +hi (nearest the light) maps to ndc -1
  P(2, 3) = -(hi.z() + lo.z()) / (hi.z() - lo.z());
  P.row(2) *= -1.0;
  Eigen::Matrix4d V = Eigen::Matrix4d::Identity();
  V.topLeftCorner<3, 3>() = R_LW;
  return (P * V).cast<float>();
}

// texture coordinates and depth in [0, 1] from light clip space
Mat4f bias_matrix() {
  Mat4f B = Mat4f::Identity() * 0.5f;
  B(3, 3) = 1.0f;
  B.block<3, 1>(0, 3).setConstant(0.5f);
  return B;
}

}  // namespace


Renderer::Renderer(const RenderOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  if (options.shadow_map_size < 16 || options.shadow_map_size > 8192)
    throw std::invalid_argument("RenderOptions.shadow_map_size: must be 16..8192");
  if (options.pcf_taps != 1 && options.pcf_taps != 2 && options.pcf_taps != 4)
    throw std::invalid_argument("RenderOptions.pcf_taps: must be 1, 2 or 4");
  if (options.max_canvases < 1) throw std::invalid_argument("RenderOptions.max_canvases: must be at least 1");
  const int attribs[] = {OSMESA_FORMAT,     OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_PROFILE, OSMESA_COMPAT_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  m.ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (m.ctx == nullptr) throw std::runtime_error("OSMesaCreateContextAttribs failed (GL 3.3 compat)");
  m.dummy.assign(4 * 4 * 4, 0);
  m.make_current();
  m.depth = gl::make_program("depth", gl::shaders::kDepthVertex, gl::shaders::kDepthFragment);
  m.id = gl::make_program("id", gl::shaders::kIdVertex, gl::shaders::kIdFragment);
  m.background = gl::make_program("background", gl::shaders::kBackgroundVertex, gl::shaders::kBackgroundFragment);
  glGenVertexArrays(1, &m.empty_vao);
  m.meshes = gl::make_meshes();
  m.shadow_meshes = gl::make_shadow_meshes();
  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  m.options.msaa_samples = std::clamp(options.msaa_samples, 0, static_cast<int>(max_samples));
  m.targets.create_shadow(m.options.shadow_map_size);
  gl::check("Renderer()");
}

Renderer::~Renderer() {
  Impl& m = *impl_;
  if (m.ctx == nullptr) return;
  m.make_current();
  m.targets.destroy();
  for (auto& [id, c] : m.canvases) c.targets.destroy();
  for (auto& mesh : m.meshes) gl::destroy(mesh);
  for (auto& mesh : m.shadow_meshes) gl::destroy(mesh);
  glDeleteVertexArrays(1, &m.empty_vao);
  for (auto& [variant, p] : m.lit) glDeleteProgram(p);
  for (GLuint p : {m.depth, m.id, m.background}) glDeleteProgram(p);
  OSMesaDestroyContext(m.ctx);
}

const RenderOptions& Renderer::options() const { return impl_->options; }

void Renderer::drop_canvas(uint64_t canvas) {
  Impl& m = *impl_;
  const auto it = m.canvases.find(canvas);
  if (it == m.canvases.end()) return;
  m.make_current();
  it->second.targets.destroy();
  m.canvases.erase(it);
}

size_t Renderer::canvases() const { return impl_->canvases.size(); }

Renderer::Impl::Canvas& Renderer::Impl::canvas(uint64_t id) {
  const auto it = canvases.find(id);
  if (it != canvases.end()) return it->second;
  if (static_cast<int>(canvases.size()) >= options.max_canvases) {
    auto oldest = std::min_element(canvases.begin(), canvases.end(),
                                   [](const auto& a, const auto& b) { return a.second.last_used < b.second.last_used; });
    oldest->second.targets.destroy();
    canvases.erase(oldest);
  }
  return canvases[id];
}
const RenderTimings& Renderer::last_timings() const { return impl_->timings; }

std::string Renderer::gl_renderer() const {
  impl_->make_current();
  return reinterpret_cast<const char*>(glGetString(GL_RENDERER));
}

GLuint Renderer::Impl::lit_program(int variant) {
  auto it = lit.find(variant);
  if (it != lit.end()) return it->second;
  const std::string prefix = "#version 330 core\n#define WOOD " + std::to_string((variant & kVariantWood) ? 1 : 0) +
                             "\n#define SHADOWS " + std::to_string((variant & kVariantShadows) ? 1 : 0) +
                             "\n#define UNLIT " + std::to_string((variant & kVariantUnlit) ? 1 : 0) +
                             "\n#define NUM_LIGHTS " + std::to_string(variant >> kVariantLightShift) +
                             "\n#define PCF_TAPS " + std::to_string(options.pcf_taps) + "\n";
  const std::string vertex = prefix + gl::shaders::kLitVertex;
  const std::string fragment = prefix + gl::shaders::kLitFragment;
  const GLuint p = gl::make_program(("lit/" + std::to_string(variant)).c_str(), vertex.c_str(), fragment.c_str());
  lit.emplace(variant, p);
  return p;
}

void Renderer::Impl::sort_instances(const RenderScene& scene, const PixelRect* clip) {
  for (auto& [variant, lists] : opaque)
    for (auto& v : lists) v.clear();
  translucent.clear();
  if (clip == nullptr) {
    for (auto& v : casters) v.clear();
    caster_bounds.setEmpty();
    drawn.clear();
    drawn_kinds.clear();
  }
  const int num_lights = std::min<int>(static_cast<int>(scene.lights.size()), gl::shaders::kMaxLights);
  const bool shadows = options.shadows && num_lights > 0 && scene.lights[0].casts_shadow;
  std::map<int, std::array<std::vector<std::pair<double, gl::Instance>>, 3>> back_to_front, front_to_back;
  // index: the drawable's place in scene.drawables, -1 for an overlay's piece
  auto add = [&](const Drawable& d, int index) {
    const int k = static_cast<int>(d.kind);
    const gl::Instance inst = gl::make_instance(d);
    if (clip == nullptr && index >= 0) {
      drawn.push_back(inst);
      drawn_kinds.push_back(static_cast<uint8_t>(k | (d.casts_shadow ? 4 : 0)));  // what the instance leaves out
    }
    if (clip != nullptr && index >= 0 && !covers[index].meets(*clip)) return;
    const int variant = d.material.unlit ? kVariantUnlit
                                         : ((d.material.wood ? kVariantWood : 0) | (shadows ? kVariantShadows : 0) |
                                            (num_lights << kVariantLightShift));
    if (d.material.alpha < 1.0f)
      back_to_front[variant][k].emplace_back(scene.camera.depth(d.X_WS.translation()), inst);
    else  // keyed by the far side of the bounding sphere: the table, under everything, sorts last
      front_to_back[variant][k].emplace_back(scene.camera.depth(d.X_WS.translation()) + 0.5 * d.size.norm(), inst);
    if (clip == nullptr && d.casts_shadow && !d.material.unlit && d.material.alpha >= 1.0f) {
      casters[k].push_back(inst);
      const double r = 0.5 * d.size.norm();  // bounding sphere
      caster_bounds.extend(d.X_WS.translation() - Eigen::Vector3d::Constant(r));
      caster_bounds.extend(d.X_WS.translation() + Eigen::Vector3d::Constant(r));
    }
  };
  for (size_t i = 0; i < scene.drawables.size(); ++i) add(scene.drawables[i], static_cast<int>(i));
  // a polyline is a chain of unlit tubes with round joints
  for (const Polyline& line : scene.polylines) {
    Material m;
    m.base_color = line.color;
    m.alpha = line.alpha;
    m.unlit = true;
    for (size_t i = 0; i < line.points_W.size(); ++i) {
      Drawable joint;
      joint.kind = ShapeKind::kSphere;
      joint.X_WS.translation() = line.points_W[i];
      joint.size.setConstant(2 * line.radius);
      joint.material = m;
      joint.casts_shadow = false;
      add(joint, -1);
      if (i + 1 == line.points_W.size()) break;
      const Eigen::Vector3d a = line.points_W[i], b = line.points_W[i + 1];
      if ((b - a).norm() <= 0.0) continue;
      Drawable seg;
      seg.kind = ShapeKind::kCylinder;
      seg.X_WS.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), b - a).toRotationMatrix();
      seg.X_WS.translation() = 0.5 * (a + b);
      seg.size = Eigen::Vector3d(2 * line.radius, 2 * line.radius, (b - a).norm());
      seg.material = m;
      seg.casts_shadow = false;
      add(seg, -1);
    }
  }
  // opaque shapes front to back: llvmpipe tests depth before it shades, so
  // whatever is hidden behind a shape drawn earlier costs almost nothing
  for (auto& [variant, lists] : front_to_back)
    for (int k = 0; k < 3; ++k) {
      auto& v = lists[k];
      std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      for (auto& [depth_m, inst] : v) opaque[variant][k].push_back(inst);
    }
  for (auto& [variant, lists] : back_to_front)
    for (int k = 0; k < 3; ++k) {
      auto& v = lists[k];
      std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      for (auto& [depth_m, inst] : v) translucent[variant][k].push_back(inst);
    }
}

static bool same_instances(const std::vector<gl::Instance>& a, const std::vector<gl::Instance>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(gl::Instance)) == 0);
}

void Renderer::Impl::measure_reach(const RenderScene& scene, double texel_m) {
  const Camera& cam = scene.camera;
  const int w = cam.width, h = cam.height;
  const PixelRect whole{0, 0, w, h};
  const bool shadows = options.shadows && !scene.lights.empty() && scene.lights[0].casts_shadow;
  const Eigen::Vector3d L = shadows ? scene.lights[0].towards_light_W.normalized() : Eigen::Vector3d::UnitZ();
  // a shadow falls along -L onto whatever is below the caster, down to the
  // floor of the shadow bounds (below it the shader keeps the key light out:
  // the table top, which casts no shadow of its own, shades the legs); it is
  // blurred and looked up off the surface by a few texels (PCF, the normal offset)
  const double z_floor = scene.shadow_bounds_W.min().z();
  const double shadow_pad = (3.0 + options.shadow_softness) * texel_m + 0.002;
  // the pixels whose centres the box c +- half (swept down along -L) can
  // cover, with two pixels to spare; all of them when a corner is behind the eye
  auto rect_of = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& half, bool sweep) {
    double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d p = c + Eigen::Vector3d(k & 1 ? half.x() : -half.x(), k & 2 ? half.y() : -half.y(),
                                                    k & 4 ? half.z() : -half.z());
      for (int s = 0; s < (sweep ? 2 : 1); ++s) {
        const Eigen::Vector3d q = s == 0 ? p : Eigen::Vector3d(p - L * (std::max(0.0, p.z() - z_floor) / L.z()));
        const auto uv = cam.project(q);
        if (!uv) return whole;
        u0 = std::min(u0, uv->x());
        u1 = std::max(u1, uv->x());
        v0 = std::min(v0, uv->y());
        v1 = std::max(v1, uv->y());
      }
    }
    // image rows (v, down) to GL's window rows (up); far off-screen clamps first
    const double big = 4.0 * (w + h);
    auto at = [&](double x) { return static_cast<int>(std::clamp(x, -big, big)); };
    PixelRect r{at(std::floor(u0)) - 2, at(std::floor(h - v1)) - 2, at(std::ceil(u1)) + 2, at(std::ceil(h - v0)) + 2};
    r = {std::max(r.x0, 0), std::max(r.y0, 0), std::min(r.x1, w), std::min(r.y1, h)};
    return r.empty() ? PixelRect{} : r;
  };
  const size_t n = scene.drawables.size();
  covers.resize(n);
  reach.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Drawable& d = scene.drawables[i];
    const Eigen::Vector3d c = d.X_WS.translation();
    const Eigen::Vector3d half = d.X_WS.linear().cwiseAbs() * (0.5 * d.size);
    covers[i] = rect_of(c, half + Eigen::Vector3d::Constant(1e-4), false);
    const bool casts = shadows && d.casts_shadow && !d.material.unlit && d.material.alpha >= 1.0f;
    if (!casts)
      reach[i] = covers[i];
    else if (L.z() < 0.1)  // a grazing light throws shadows across everything
      reach[i] = whole;
    else
      reach[i] = rect_of(c, half + Eigen::Vector3d::Constant(shadow_pad), true);
  }
}

std::vector<PixelRect> Renderer::Impl::changed_rects(const Canvas& last) const {
  std::vector<PixelRect> parts;
  for (size_t i = 0; i < drawn.size(); ++i)
    if (std::memcmp(&drawn[i], &last.drawn[i], sizeof(gl::Instance)) != 0)
      for (const PixelRect& r : {reach[i], last.reach[i]})
        if (!r.empty()) parts.push_back(r);
  if (parts.empty()) return {};
  PixelRect all;
  for (const PixelRect& r : parts) all = all.joined(r);
  // two rectangles where that draws clearly fewer pixels (two arms apart):
  // the best cut of the parts ordered by their centres across or up
  std::vector<PixelRect> best{all};
  long best_area = all.area() * 3 / 4;
  for (int axis = 0; axis < 2; ++axis) {
    std::vector<PixelRect> order = parts;
    std::sort(order.begin(), order.end(), [&](const PixelRect& a, const PixelRect& b) {
      return axis == 0 ? a.x0 + a.x1 < b.x0 + b.x1 : a.y0 + a.y1 < b.y0 + b.y1;
    });
    std::vector<PixelRect> tail(order.size());
    for (size_t k = order.size(); k-- > 0;) tail[k] = k + 1 < order.size() ? order[k].joined(tail[k + 1]) : order[k];
    PixelRect head;
    for (size_t k = 0; k + 1 < order.size(); ++k) {
      head = head.joined(order[k]);
      const long area = head.area() + tail[k + 1].area();
          if (area < best_area) {
        best_area = area;
        best = {head, tail[k + 1]};
      }
    }
  }
  return best;
}

void Renderer::Impl::shadow_pass(const RenderScene&, const Mat4f& light_vp) {
  bool unchanged = map_valid && light_vp == map_light_vp;
  for (int k = 0; k < 3 && unchanged; ++k) unchanged = same_instances(casters[k], map_casters[k]);
  if (unchanged) return;
  // the same light frame and casters, some moved: only the texels the moved
  // ones cover, then or now, are drawn again (partial_redraw), the rest of
  // the map is what the casters that stayed put drew there
  const int size = options.shadow_map_size;
  PixelRect texels{0, 0, size, size};
  bool same_casters = options.partial_redraw && map_valid && light_vp == map_light_vp;
  for (int k = 0; k < 3 && same_casters; ++k) same_casters = casters[k].size() == map_casters[k].size();
  if (same_casters) {
    // a caster's box, from its instance, in map texels (two to spare)
    auto texels_of = [&](const gl::Instance& in) {
      const Eigen::Map<const Mat4f> X(in.pose);
      const Eigen::Vector3f half =
          X.topLeftCorner<3, 3>().cwiseAbs() * (0.5f * Eigen::Vector3f(in.scale[0], in.scale[1], in.scale[2]));
      float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3f p = X.block<3, 1>(0, 3) + Eigen::Vector3f(c & 1 ? half.x() : -half.x(),
                                                                         c & 2 ? half.y() : -half.y(),
                                                                         c & 4 ? half.z() : -half.z());
        const Eigen::Vector4f ndc = light_vp * p.homogeneous();  // orthographic: w = 1
        x0 = std::min(x0, ndc.x());
        x1 = std::max(x1, ndc.x());
        y0 = std::min(y0, ndc.y());
        y1 = std::max(y1, ndc.y());
      }
      auto at = [&](float v) { return static_cast<int>(std::clamp((v + 1.0f) * 0.5f * size, -1.0f, size + 1.0f)); };
      PixelRect r{at(x0) - 2, at(y0) - 2, at(x1) + 3, at(y1) + 3};
      return PixelRect{std::max(r.x0, 0), std::max(r.y0, 0), std::min(r.x1, size), std::min(r.y1, size)};
    };
    texels = {};
    for (int k = 0; k < 3; ++k)
      for (size_t i = 0; i < casters[k].size(); ++i)
        if (std::memcmp(&casters[k][i], &map_casters[k][i], sizeof(gl::Instance)) != 0)
          texels = texels.joined(texels_of(casters[k][i])).joined(texels_of(map_casters[k][i]));
  }
  map_casters = casters;
  map_light_vp = light_vp;
  map_valid = true;
  if (texels.empty()) return;  // what moved covers no texel of the map
  glBindFramebuffer(GL_FRAMEBUFFER, targets.shadow_fbo);
  glViewport(0, 0, size, size);
  const bool scissor = texels.area() < static_cast<long>(size) * size;
  struct ScissorOff {  // also when a draw throws
    ~ScissorOff() { glDisable(GL_SCISSOR_TEST); }
  } scissor_off;
  if (scissor) {
    glEnable(GL_SCISSOR_TEST);
    glScissor(texels.x0, texels.y0, texels.x1 - texels.x0, texels.y1 - texels.y0);
  }
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  // both faces: the closed shapes cast from their back faces too, which keeps
  // acne off the lit sides without a large bias
  glDisable(GL_CULL_FACE);
  glUseProgram(depth);
  set_mat4(depth, "u_viewproj", light_vp);
  for (int k = 0; k < 3; ++k) gl::draw_instanced(shadow_meshes[k], casters[k]);
}

void Renderer::Impl::set_lit_uniforms(GLuint prog, const RenderScene& scene, const Mat4f& light_vp) {
  const Camera& cam = scene.camera;
  const Mat4f vp = (cam.projection_gl() * cam.view_gl()).cast<float>();
  set_mat4(prog, "u_viewproj", vp);
  set_mat4(prog, "u_shadow_matrix", bias_matrix() * light_vp);
  const Eigen::Vector3f eye = cam.position_W().cast<float>();
  glUniform3fv(glGetUniformLocation(prog, "u_eye_W"), 1, eye.data());
  const int n = std::min<int>(static_cast<int>(scene.lights.size()), gl::shaders::kMaxLights);
  std::vector<float> dirs, cols;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3f d = scene.lights[k].towards_light_W.normalized().cast<float>();
    Eigen::Vector3f c;
    for (int i = 0; i < 3; ++i) c[i] = srgb_to_linear(std::min(1.0f, scene.lights[k].color[i])) * scene.lights[k].intensity;
    dirs.insert(dirs.end(), d.data(), d.data() + 3);
    cols.insert(cols.end(), c.data(), c.data() + 3);
  }
  if (n > 0) {
    glUniform3fv(glGetUniformLocation(prog, "u_light_dir"), n, dirs.data());
    glUniform3fv(glGetUniformLocation(prog, "u_light_color"), n, cols.data());
  }
  glUniform3fv(glGetUniformLocation(prog, "u_ambient_sky"), 1, scene.ambient_sky.data());
  glUniform3fv(glGetUniformLocation(prog, "u_ambient_ground"), 1, scene.ambient_ground.data());
  glUniform1f(glGetUniformLocation(prog, "u_normal_offset"), 1.5f * shadow_texel_m);
  glUniform1f(glGetUniformLocation(prog, "u_shadow_floor_z"), static_cast<float>(scene.shadow_bounds_W.min().z()));
  glUniform1f(glGetUniformLocation(prog, "u_shadow_radius"),
              options.shadow_softness / static_cast<float>(options.shadow_map_size));
  const Eigen::Vector3f hl(srgb_to_linear(1.0f), srgb_to_linear(0.78f), srgb_to_linear(0.25f));
  glUniform3fv(glGetUniformLocation(prog, "u_highlight"), 1, hl.data());
  glUniform1i(glGetUniformLocation(prog, "u_shadow_map"), 0);
}

void Renderer::Impl::shaded_pass(const RenderScene& scene, const Mat4f& light_vp, GLuint fbo) {
  const Camera& cam = scene.camera;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, cam.width, cam.height);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  glClear(GL_DEPTH_BUFFER_BIT);

  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, targets.shadow_tex);
  // the arms and tools, then the boxes: the wood variant (the tower) before
  // the plain one, whose table sorts last
  constexpr int kKindOrder[3] = {static_cast<int>(ShapeKind::kCylinder), static_cast<int>(ShapeKind::kSphere),
                                 static_cast<int>(ShapeKind::kBox)};
  for (int k : kKindOrder)
    for (auto it = opaque.rbegin(); it != opaque.rend(); ++it) {
      if (it->second[k].empty()) continue;
      const GLuint prog = lit_program(it->first);
      glUseProgram(prog);
      set_lit_uniforms(prog, scene, light_vp);
      gl::draw_instanced(meshes[k], it->second[k]);
    }

  // the gradient behind it all, at the far plane: only where nothing was drawn
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_FALSE);
  glDisable(GL_CULL_FACE);
  glUseProgram(background);
  glUniform3fv(glGetUniformLocation(background, "u_top"), 1, scene.background.top.data());
  glUniform3fv(glGetUniformLocation(background, "u_bottom"), 1, scene.background.bottom.data());
  glUniform1f(glGetUniformLocation(background, "u_height"), static_cast<float>(cam.height));
  glBindVertexArray(empty_vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);

  // translucent shapes last, back to front, without writing depth
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  for (auto& [variant, lists] : translucent) {
    const GLuint prog = lit_program(variant);
    glUseProgram(prog);
    set_lit_uniforms(prog, scene, light_vp);
    for (int k = 0; k < 3; ++k) gl::draw_instanced(meshes[k], lists[k]);
  }
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
}

void Renderer::Impl::make_frame_key(const RenderScene& scene) {
  frame_key.clear();
  auto put = [&](const auto& v) {
    for (int i = 0; i < static_cast<int>(v.size()); ++i) frame_key.push_back(static_cast<float>(v.data()[i]));
  };
  const Camera& cam = scene.camera;
  frame_key.push_back(static_cast<float>(cam.width));
  frame_key.push_back(static_cast<float>(cam.height));
  put(Eigen::Matrix4d(cam.projection_gl() * cam.view_gl()));
  put(cam.position_W());
  for (const DirectionalLight& l : scene.lights) {
    put(l.towards_light_W);
    put(l.color);
    frame_key.push_back(l.intensity);
    frame_key.push_back(l.casts_shadow ? 1.0f : 0.0f);
  }
  put(scene.ambient_sky);
  put(scene.ambient_ground);
  put(scene.background.top);
  put(scene.background.bottom);
  put(scene.shadow_bounds_W.min());
  put(scene.shadow_bounds_W.max());
  for (const Polyline& line : scene.polylines) {
    frame_key.push_back(static_cast<float>(line.points_W.size()));
    for (const Eigen::Vector3d& p : line.points_W) put(p);
    frame_key.push_back(static_cast<float>(line.radius));
    put(line.color);
    frame_key.push_back(line.alpha);
  }
}

void Renderer::Impl::read_back_rect(GLuint fbo, int w, const PixelRect& r, std::vector<uint8_t>& into) {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glPixelStorei(GL_PACK_ROW_LENGTH, w);
  glReadPixels(r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0, GL_RGBA, GL_UNSIGNED_BYTE,
               into.data() + 4 * (static_cast<size_t>(r.y0) * w + r.x0));
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
}

void Renderer::Impl::read_back(GLuint fbo, int w, int h) {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  pixels.resize(static_cast<size_t>(w) * h * 4);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
}

FrameView Renderer::render_frame(const RenderScene& scene, uint64_t canvas) {
  Impl& m = *impl_;
  scene.camera.validate();
  const auto t_start = std::chrono::steady_clock::now();
  m.make_current();
  const int w = scene.camera.width, h = scene.camera.height;
  Impl::Canvas& c = m.canvas(canvas);
  c.last_used = ++m.frames;
  c.targets.ensure_size(w, h, m.options.msaa_samples);
  m.sort_instances(scene);
  m.make_frame_key(scene);
  // the view of the picture in hand, and the same drawables: nothing to draw
  const bool same_view = c.valid && m.frame_key == c.frame_key && m.drawn_kinds == c.drawn_kinds;
  if (same_view && same_instances(m.drawn, c.drawn)) {
    m.timings = RenderTimings{};
    m.timings.reused = true;
    m.timings.redrawn = 0.0;
    return {w, h, c.pixels.data()};
  }
  Mat4f light_vp = Mat4f::Identity();
  if (m.caster_bounds.isEmpty()) m.caster_bounds.extend(scene.shadow_bounds_W.center());  // nothing casts: an empty map
  if (!scene.lights.empty())
    light_vp = light_viewproj(scene.lights[0], m.caster_bounds, scene.shadow_bounds_W, m.options.shadow_map_size,
                              &m.shadow_texel_m);
  m.measure_reach(scene, m.shadow_texel_m);
  // the same view and shadow map frame: only the pixels the changes reach
  const PixelRect whole{0, 0, w, h};
  std::vector<PixelRect> rects{whole};
  const bool partial = m.options.partial_redraw && same_view && light_vp == c.light_vp &&
                       c.targets.color_fbo == c.targets.resolve_fbo;
  auto area_of = [](const std::vector<PixelRect>& rs) {
    long area = 0;
    for (const PixelRect& r : rs) area += r.area();
    return area;
  };
  if (partial) {
    rects = m.changed_rects(c);
    if (area_of(rects) > whole.area() * 4 / 5) rects = {whole};  // cheaper in one go
  }
  const bool whole_frame = rects.size() == 1 && rects[0].area() == whole.area();
  c.valid = false;
  if (!rects.empty() && m.options.shadows && !scene.lights.empty() && scene.lights[0].casts_shadow)
    m.shadow_pass(scene, light_vp);
  if (whole_frame) {
    m.shaded_pass(scene, light_vp, c.targets.color_fbo);
  } else {
    struct ScissorOff {  // also when a pass throws: later frames draw whole
      ~ScissorOff() { glDisable(GL_SCISSOR_TEST); }
    } scissor_off;
    glEnable(GL_SCISSOR_TEST);
    for (const PixelRect& r : rects) {
      m.sort_instances(scene, &r);
      glScissor(r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0);
      m.shaded_pass(scene, light_vp, c.targets.color_fbo);
    }
  }
  // resolve the samples into the single-sample target and read it
  if (c.targets.color_fbo != c.targets.resolve_fbo) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, c.targets.color_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, c.targets.resolve_fbo);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  const auto t_submit = std::chrono::steady_clock::now();
  const size_t bytes = static_cast<size_t>(w) * h * 4;
  c.raw.resize(bytes);
  c.pixels.resize(bytes);
  // a whole frame is read into `pixels` and anti-aliased there, `raw` getting
  // a copy on the way; a partial one is read into `raw`, its rectangles then
  // anti-aliased into `pixels`
  for (const PixelRect& r : rects) m.read_back_rect(c.targets.resolve_fbo, w, r, whole_frame ? c.pixels : c.raw);
  gl::check("render_frame");
  const auto t_read = std::chrono::steady_clock::now();
  if (whole_frame) {
    if (m.options.post_aa)
      post_aa(c.pixels.data(), w, h, m.aa_scratch, {}, c.raw.data());
    else
      c.raw.assign(c.pixels.begin(), c.pixels.end());
  } else {
    for (const PixelRect& r : rects) {
      if (m.options.post_aa) {
        post_aa_region(c.raw.data(), c.pixels.data(), w, h, r.x0, r.y0, r.x1, r.y1, m.aa_piece, m.aa_scratch);
      } else {
        for (int y = r.y0; y < r.y1; ++y) {
          const size_t at = 4 * (static_cast<size_t>(y) * w + r.x0);
          std::memcpy(c.pixels.data() + at, c.raw.data() + at, 4 * static_cast<size_t>(r.x1 - r.x0));
        }
      }
    }
  }
  const auto t_end = std::chrono::steady_clock::now();
  m.timings.submit_ms = std::chrono::duration<double, std::milli>(t_submit - t_start).count();
  m.timings.execute_ms = std::chrono::duration<double, std::milli>(t_read - t_submit).count();
  m.timings.post_aa_ms = std::chrono::duration<double, std::milli>(t_end - t_read).count();
  m.timings.reused = false;
  m.timings.regions = static_cast<int>(rects.size());
  m.timings.redrawn = static_cast<double>(area_of(rects)) / static_cast<double>(whole.area());
  std::swap(c.frame_key, m.frame_key);
  std::swap(c.drawn, m.drawn);
  std::swap(c.drawn_kinds, m.drawn_kinds);
  std::swap(c.reach, m.reach);
  c.light_vp = light_vp;
  c.valid = true;
  return {w, h, c.pixels.data()};
}

Image Renderer::render(const RenderScene& scene) { return to_image(render_frame(scene)); }

IdImage Renderer::render_ids(const RenderScene& scene) {
  Impl& m = *impl_;
  scene.camera.validate();
  m.make_current();
  const int w = scene.camera.width, h = scene.camera.height;
  m.targets.ensure_id_size(w, h);
  m.sort_instances(scene);
  glBindFramebuffer(GL_FRAMEBUFFER, m.targets.id_fbo);
  glViewport(0, 0, w, h);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glUseProgram(m.id);
  set_mat4(m.id, "u_viewproj", (scene.camera.projection_gl() * scene.camera.view_gl()).cast<float>());
  // only what occludes: opaque shaded shapes (overlays and ghosts are see-through)
  std::array<std::vector<gl::Instance>, 3> solid;
  for (const Drawable& d : scene.drawables)
    if (d.material.alpha >= 1.0f && !d.material.unlit)
      solid[static_cast<int>(d.kind)].push_back(gl::make_instance(d));
  for (int k = 0; k < 3; ++k) gl::draw_instanced(m.meshes[k], solid[k]);
  m.read_back(m.targets.id_fbo, w, h);
  gl::check("render_ids");
  IdImage out{w, h, std::vector<uint32_t>(static_cast<size_t>(w) * h)};
  for (int y = 0; y < h; ++y) {
    const uint8_t* src = &m.pixels[static_cast<size_t>(h - 1 - y) * w * 4];
    for (int x = 0; x < w; ++x, src += 4)
      out.ids[static_cast<size_t>(y) * w + x] =
          uint32_t(src[0]) | uint32_t(src[1]) << 8 | uint32_t(src[2]) << 16 | uint32_t(src[3]) << 24;
  }
  return out;
}

Image Renderer::render_baseline(const RenderScene& scene) { return to_image(render_baseline_frame(scene)); }

Image to_image(const FrameView& f) {
  Image img(f.width, f.height);
  for (int y = 0; y < f.height; ++y) {
    const uint8_t* src = f.rgba + static_cast<size_t>(f.height - 1 - y) * f.width * 4;
    uint8_t* dst = img.row(y);
    for (int x = 0; x < f.width; ++x, src += 4, dst += 3) std::memcpy(dst, src, 3);
  }
  return img;
}

}  // namespace jenga
