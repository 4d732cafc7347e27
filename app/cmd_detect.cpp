// jenga detect: the seed's vision sensor end to end. Scatter blocks on the
// table, render the fixed top-down camera's picture, find the blocks from its
// pixels only, and print the detections beside the ground truth.
#include <cmath>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "app/command.h"
#include "engine/imaging/png_codec.h"
#include "engine/render/renderer.h"
#include "engine/vision/block_detector.h"
#include "engine/vision/evaluation.h"
#include "engine/vision/scatter.h"

namespace jenga::app {

namespace {

struct DetectArgs {
  int blocks = 24;
  uint64_t seed = 1;
  int width = 1600;
  std::string image;  // optional: where to write the camera's picture
};

double deg(double rad) { return rad * 180.0 / M_PI; }
double mm(double m) { return m * 1000.0; }

std::function<int()> setup_detect(CLI::App& cmd) {
  auto args = std::make_shared<DetectArgs>();
  cmd.add_option("--blocks", args->blocks, "blocks to scatter")->check(CLI::Range(0, 200))->capture_default_str();
  cmd.add_option("--seed", args->seed, "seed of the scatter")->capture_default_str();
  cmd.add_option("--width", args->width, "camera image width (pixels)")->check(CLI::Range(320, 4096))->capture_default_str();
  cmd.add_option("--image", args->image, "also write the camera's picture to this PNG");
  return [args] {
    ScatterOptions so;
    so.count = args->blocks;
    so.seed = args->seed;
    std::vector<BlockInput> truth;
    try {
      truth = scatter_blocks(so);
    } catch (const std::runtime_error& e) {
      throw BadInput(std::string("--blocks: ") + e.what());
    }
    const VisionConfig cfg = default_vision_config(args->width);
    Renderer renderer(RenderOptions::still());
    const Image img = renderer.render(build_scene(vision_scene_input(truth, cfg)));
    if (!args->image.empty()) write_png(args->image, img);
    const std::vector<BlockDetection> dets = detect_blocks(img, cfg);
    const VisionScore score = score_detections(truth, dets);

    nlohmann::json out;
    out["blocks"] = args->blocks;
    out["seed"] = args->seed;
    out["camera"] = {{"width", cfg.camera.width}, {"height", cfg.camera.height}, {"height_m", cfg.camera.position_W().z()}};
    nlohmann::json jd = nlohmann::json::array();
    for (const BlockDetection& d : dets)
      jd.push_back({{"x", d.pose.x}, {"y", d.pose.y}, {"yaw", d.pose.yaw}, {"area_px", d.area_px},
                    {"expected_area_px", d.expected_area_px}, {"merged", d.merged},
                    {"estimated_count", d.estimated_count}, {"touches_border", d.touches_border}});
    out["detections"] = jd;
    nlohmann::json jt = nlohmann::json::array();
    for (size_t i = 0; i < truth.size(); ++i) {
      const BlockInput& t = truth[i];
      const DetectionMatch& m = score.matches[i];
      jt.push_back({{"id", t.id}, {"x", t.X_WB.translation().x()}, {"y", t.X_WB.translation().y()},
                    {"yaw", block_yaw(t.X_WB)}, {"detection", m.detection},
                    {"position_error_mm", mm(m.position_error)}, {"yaw_error_deg", deg(m.yaw_error)},
                    {"within_targets", m.within_targets}});
    }
    out["truth"] = jt;
    out["found"] = score.found;
    out["merged_blobs"] = score.merged_blobs;
    out["unmatched_detections"] = score.unmatched_detections;
    out["max_position_error_mm"] = mm(score.max_position_error);
    out["max_yaw_error_deg"] = deg(score.max_yaw_error);
    out["targets"] = {{"position_error_mm", 2.0}, {"yaw_error_deg", 2.0}};
    out["all_found"] = score.all_found;
    std::cout << out.dump(2) << "\n";
    return score.all_found ? kExitOk : kExitFailure;
  };
}

const bool kDetect =
    register_command({"detect", "vision sensor: scatter blocks, detect them from the top camera, compare", 41, setup_detect});

}  // namespace

}  // namespace jenga::app
