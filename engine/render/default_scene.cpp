#include "engine/render/default_scene.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "robots/model_io.h"

namespace jenga {

namespace {

Eigen::Vector3d vec3(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

Eigen::Isometry3d pose_xyz_rpy(const nlohmann::json& base) {
  const Eigen::Vector3d xyz = vec3(base.at("xyz")), rpy = vec3(base.at("rpy"));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = xyz;
  return X;
}

}  // namespace

std::vector<BlockInput> nominal_tower(int levels, const Eigen::Vector3d& size, const Eigen::Vector3d& base_W) {
  std::vector<BlockInput> blocks;
  for (int level = 0; level < levels; ++level)
    for (int slot = 0; slot < 3; ++slot) {
      BlockInput b;
      b.id = static_cast<uint32_t>(3 * level + slot);
      b.size = size;
      const double offset = (slot - 1) * size.y();  // side by side across the level
      const bool along_x = level % 2 == 0;
      b.X_WB = Eigen::Isometry3d::Identity();
      if (!along_x) b.X_WB.linear() = Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      b.X_WB.translation() = base_W + Eigen::Vector3d(along_x ? 0.0 : offset, along_x ? offset : 0.0,
                                                      (level + 0.5) * size.z());
      blocks.push_back(b);
    }
  return blocks;
}

JointVector ready_configuration() {
  JointVector q;
  // q1 turns the arm's plane towards the tower; the upper arm leans back
  // (q2), the forearm reaches forward (q2 + q3 = 1.4 rad from vertical);
  // q2 + q3 + q4 = pi/2 lays the wrist-2 axis level, and q5 then turns the
  // tool straight down, about 0.17 m from the tower axis
  q << 0.5 * M_PI, -0.7, 2.1, 0.5 * M_PI - 1.4, -0.5 * M_PI, 0.0;
  return q;
}

SceneInput default_scene_input(const DefaultSceneOptions& options, const Camera& camera) {
  const std::string path = options.scene_file.empty() ? asset_path("scene.json") : options.scene_file;
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open " + path);
  nlohmann::json j;
  try {
    f >> j;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  if (options.levels < 0) throw std::invalid_argument("levels: must be >= 0");
  SceneInput in;
  in.camera = camera;
  try {
    in.table_size = vec3(j.at("table").at("size"));
    in.table_top_z = j.at("table").at("top_z").get<double>();
    in.pedestal_size = vec3(j.at("pedestal").at("size"));
    in.pedestal_center = {j.at("pedestal").at("center").at(0).get<double>(),
                          j.at("pedestal").at("center").at(1).get<double>()};
    const auto& blk = j.at("tower").at("block");
    const Eigen::Vector3d size(blk.at("length").get<double>(), blk.at("width").get<double>(),
                               blk.at("height").get<double>());
    const Eigen::Vector3d base(in.pedestal_center.x(), in.pedestal_center.y(), in.table_top_z + in.pedestal_size.z());
    in.blocks = nominal_tower(options.levels, size, base);
    for (const auto& a : j.at("arms")) {
      ArmInput arm;
      arm.name = a.at("name").get<std::string>();
      arm.tool = a.at("tool").get<std::string>();
      arm.X_WB = pose_xyz_rpy(a.at("base"));
      arm.q = ready_configuration();
      in.arms.push_back(arm);
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return in;
}

}  // namespace jenga
