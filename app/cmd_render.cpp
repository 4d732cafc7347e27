// jenga render: a picture of the default scene (nominal tower, arms ready).
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include "app/command.h"
#include "engine/imaging/jpeg.h"
#include "engine/imaging/png_codec.h"
#include "engine/render/default_scene.h"
#include "engine/render/renderer.h"

namespace jenga::app {

namespace {

struct RenderArgs {
  int levels = 18;
  uint64_t seed = 0;
  std::string camera;  // AZ,EL,DIST in degrees and metres
  std::string size = "1280x720";
  std::string out;
  std::vector<uint32_t> highlight;
  bool stream = false;
  bool overlays = false;
  bool no_shadows = false;
};

// what lab mode draws, on the pusher: a translucent IK preview, the planned
// tool path towards the tower, collision spheres along its links and the
// screw axis of joint 1
void add_demo_overlays(SceneInput& in) {
  const ArmInput& pusher = in.arms[0];
  GhostArm ghost;
  ghost.arm = pusher;
  ghost.arm.q[0] -= 0.5;
  ghost.arm.q[1] += 0.35;
  in.ghosts.push_back(ghost);
  Polyline path;
  const Eigen::Vector3d from = pusher.X_WB * Eigen::Vector3d(0.0, 0.0, 0.0);
  for (int k = 0; k <= 16; ++k) {
    const double t = k / 16.0;
    const Eigen::Vector3d a(-0.16, -0.03, 0.20), b(-0.06, -0.06, 0.17);
    path.points_W.push_back(a + t * (b - a) + Eigen::Vector3d(0, 0, 0.06 * std::sin(M_PI * t)));
  }
  in.paths.push_back(path);
  Polyline axis;
  axis.points_W = {from + Eigen::Vector3d(0, 0, -0.0), from + Eigen::Vector3d(0, 0, 0.75)};
  axis.radius = 0.0015;
  axis.color = Color(0.2f, 0.9f, 0.4f);
  in.paths.push_back(axis);
  for (int k = 0; k < 4; ++k) {
    SphereOverlay s;
    s.center_W = from + Eigen::Vector3d(0, 0, 0.05 + 0.04 * k);
    s.radius = 0.055;
    s.alpha = 0.25f;
    in.spheres.push_back(s);
  }
  if (in.highlighted.empty()) in.highlighted.push_back(28);
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::function<int()> setup_render(CLI::App& cmd) {
  auto args = std::make_shared<RenderArgs>();
  cmd.add_option("--levels", args->levels, "tower levels")
      ->check(CLI::Range(0, 40))
      ->capture_default_str();
  cmd.add_option("--seed", args->seed, "seed of the grain variation (added to block ids)")
      ->capture_default_str();
  cmd.add_option("--camera", args->camera, "orbit camera AZ,EL,DIST (degrees, degrees, metres)");
  cmd.add_option("--size", args->size, "image size WxH")->capture_default_str();
  cmd.add_option("--out", args->out, "output file, .png or .jpg")->required();
  cmd.add_option("--highlight", args->highlight, "block ids to highlight");
  cmd.add_flag("--stream", args->stream,
               "the stream's fast settings (post-process AA, one bilinear PCF tap) instead of a still's");
  cmd.add_flag("--no-shadows", args->no_shadows, "no shadow map");
  cmd.add_flag(
      "--overlays", args->overlays,
      "show the overlays the UI uses: a ghost arm, a tool path, collision spheres, a screw axis");
  return [args] {
    const auto wh = parse_numbers(args->size, 'x', 2, "--size");
    if (wh[0] < 16 || wh[1] < 16 || wh[0] > kMaxImageSide || wh[1] > kMaxImageSide)
      throw BadInput("--size: each side must be 16.." + std::to_string(kMaxImageSide));
    OrbitView view;
    if (!args->camera.empty()) {
      const auto c = parse_numbers(args->camera, ',', 3, "--camera");
      view.azimuth = c[0] * M_PI / 180.0;
      view.elevation = c[1] * M_PI / 180.0;
      view.distance = c[2];
      try {
        view.validate();
      } catch (const std::invalid_argument& e) {
        throw BadInput(std::string("--camera: ") + e.what());
      }
    }
    if (!ends_with(args->out, ".png") && !ends_with(args->out, ".jpg") &&
        !ends_with(args->out, ".jpeg"))
      throw BadInput("--out: must end in .png or .jpg");
    const Camera camera = orbit_camera(view, static_cast<int>(wh[0]), static_cast<int>(wh[1]));
    DefaultSceneOptions opts;
    opts.levels = args->levels;
    SceneInput input = default_scene_input(opts, camera);
    input.highlighted = args->highlight;
    if (args->overlays && !input.arms.empty()) add_demo_overlays(input);
    RenderScene scene = build_scene(input);
    for (Drawable& d : scene.drawables)
      if (d.material.wood) d.material.grain_seed += static_cast<uint32_t>(args->seed);
    RenderOptions ro = args->stream ? RenderOptions{} : RenderOptions::still();
    ro.shadows = !args->no_shadows;
    Renderer renderer(ro);
    const Image img = renderer.render(scene);
    if (ends_with(args->out, ".png"))
      write_png(args->out, img);
    else
      write_file(args->out, encode_jpeg(img));
    std::cout << "{\"out\": \"" << args->out << "\", \"width\": " << img.width
              << ", \"height\": " << img.height << "}\n";
    return kExitOk;
  };
}

const bool kRender =
    register_command({"render", "a picture of the default scene (PNG or JPEG)", 40, setup_render});

}  // namespace

}  // namespace jenga::app
