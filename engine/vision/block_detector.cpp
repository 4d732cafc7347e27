#include "engine/vision/block_detector.h"

#include <cmath>

namespace jenga {

namespace {

// wraps an angle difference of an axis (period pi) into [-pi/2, pi/2)
double wrap_half_turn(double a) {
  a = std::fmod(a + 0.5 * M_PI, M_PI);
  if (a < 0) a += M_PI;
  return a - 0.5 * M_PI;
}

double wrap_yaw(double yaw) {
  yaw = std::fmod(yaw, M_PI);
  return yaw < 0 ? yaw + M_PI : yaw;
}

// the world yaw of an image direction at image point uv, on the plane z
double world_yaw(const Camera& cam, const Eigen::Vector2d& uv, double image_angle, double z) {
  constexpr double kStep = 10.0;  // pixels: long enough for precision, short enough to stay local
  const auto a = image_to_plane(cam, uv, z);
  const auto b = image_to_plane(cam, uv + kStep * Eigen::Vector2d(std::cos(image_angle), std::sin(image_angle)), z);
  if (!a || !b) return 0.0;
  const Eigen::Vector2d d = *b - *a;
  return std::atan2(d.y(), d.x());
}

}  // namespace

VisionConfig default_vision_config(int width) {
  VisionConfig c;
  constexpr double kHeight = 2.0;  // m above the table: side faces show at most 15 mm * 0.75 / 2 = 6 mm
  c.camera = top_down_camera(Eigen::Vector3d::Zero(), kHeight, 1.22, 0.92, width);
  return c;
}

std::vector<BlockDetection> detect_blocks(const Image& image, const VisionConfig& cfg) {
  const Camera& cam = cfg.camera;
  if (image.width != cam.width || image.height != cam.height)
    throw std::invalid_argument("detect_blocks: image size differs from the camera's");
  const double top_z = cfg.table_top_z + cfg.block_size.z();

  // the area of one block's silhouette under the image centre, for the noise floor
  const FlatBlockPose centre_pose{cam.position_W().x(), cam.position_W().y(), 0.0};
  const double nominal_area = polygon_moments(block_silhouette(cam, centre_pose, cfg.block_size, cfg.table_top_z)).area;
  const auto mask = wood_mask(image, cfg.threshold);
  const auto blobs = connected_components(mask, image.width, image.height,
                                          static_cast<int64_t>(cfg.min_area_fraction * nominal_area));

  std::vector<BlockDetection> out;
  for (const Blob& b : blobs) {
    BlockDetection d;
    d.centroid_px = b.centroid();
    d.area_px = static_cast<double>(b.area);
    d.touches_border = b.touches_border;
    const auto c_W = image_to_plane(cam, d.centroid_px, top_z);
    if (!c_W) continue;
    // first guess: the blob's centre and axis taken to the block-top plane
    FlatBlockPose pose{c_W->x(), c_W->y(), world_yaw(cam, d.centroid_px, b.orientation(), top_z)};
    // then move the model until its silhouette has the blob's centroid and axis
    PolygonMoments sil;
    for (int it = 0; it < cfg.refine_iterations; ++it) {
      sil = polygon_moments(block_silhouette(cam, pose, cfg.block_size, cfg.table_top_z));
      const auto at_model = image_to_plane(cam, sil.centroid, top_z);
      const auto at_blob = image_to_plane(cam, d.centroid_px, top_z);
      if (!at_model || !at_blob) break;
      pose.x += at_blob->x() - at_model->x();
      pose.y += at_blob->y() - at_model->y();
      const double yaw_blob = world_yaw(cam, d.centroid_px, b.orientation(), top_z);
      const double yaw_model = world_yaw(cam, sil.centroid, sil.orientation(), top_z);
      pose.yaw += wrap_half_turn(yaw_blob - yaw_model);
    }
    sil = polygon_moments(block_silhouette(cam, pose, cfg.block_size, cfg.table_top_z));
    pose.yaw = wrap_yaw(pose.yaw);
    d.pose = pose;
    d.expected_area_px = sil.area;
    const double ratio = sil.area > 0 ? d.area_px / sil.area : 0.0;
    d.merged = ratio > cfg.merged_area_ratio;
    d.estimated_count = std::max(1, static_cast<int>(std::lround(ratio)));
    out.push_back(d);
  }
  return out;
}

SceneInput vision_scene_input(const std::vector<BlockInput>& blocks, const VisionConfig& cfg) {
  SceneInput in;
  in.camera = cfg.camera;
  in.table_top_z = cfg.table_top_z;
  in.table_legs = false;
  in.pedestal = false;
  in.blocks = blocks;
  return in;
}

}  // namespace jenga
