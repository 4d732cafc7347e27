#include "engine/vision/scatter.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace jenga {

namespace {

struct Footprint {
  Eigen::Vector2d c;
  Eigen::Vector2d axis_x, axis_y;  // unit
  Eigen::Vector2d half;
};

Footprint footprint(const Eigen::Vector2d& c, double yaw, const Eigen::Vector2d& half) {
  return {c, {std::cos(yaw), std::sin(yaw)}, {-std::sin(yaw), std::cos(yaw)}, half};
}

// separating-axis test of two rectangles grown by `gap` / 2 each
bool overlap(const Footprint& a, const Footprint& b, double gap) {
  const Eigen::Vector2d d = b.c - a.c;
  for (const Eigen::Vector2d& n : {a.axis_x, a.axis_y, b.axis_x, b.axis_y}) {
    const double ra = (a.half.x() + 0.5 * gap) * std::abs(a.axis_x.dot(n)) + (a.half.y() + 0.5 * gap) * std::abs(a.axis_y.dot(n));
    const double rb = (b.half.x() + 0.5 * gap) * std::abs(b.axis_x.dot(n)) + (b.half.y() + 0.5 * gap) * std::abs(b.axis_y.dot(n));
    if (std::abs(d.dot(n)) > ra + rb) return false;
  }
  return true;
}

bool inside(const Footprint& f, const Eigen::AlignedBox2d& box) {
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      const Eigen::Vector2d p = f.c + sx * f.half.x() * f.axis_x + sy * f.half.y() * f.axis_y;
      if (!box.contains(p)) return false;
    }
  return true;
}

bool in_annulus(const Footprint& f, const Eigen::Vector2d& c, double r_min, double r_max) {
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      const double r = (f.c + sx * f.half.x() * f.axis_x + sy * f.half.y() * f.axis_y - c).norm();
      if (r < r_min || r > r_max) return false;
    }
  return true;
}

// separating-axis test of a footprint against an axis-aligned box
bool touches(const Footprint& f, const Eigen::AlignedBox2d& box) {
  const Footprint b{box.center(), {1, 0}, {0, 1}, 0.5 * box.sizes()};
  return overlap(f, b, 0.0);
}

}  // namespace

std::vector<Eigen::AlignedBox2d> default_scatter_regions() {
  return {Eigen::AlignedBox2d(Eigen::Vector2d(0.03, -0.42), Eigen::Vector2d(0.57, -0.10)),
          Eigen::AlignedBox2d(Eigen::Vector2d(-0.57, 0.10), Eigen::Vector2d(-0.03, 0.42))};
}

double block_yaw(const Eigen::Isometry3d& X_WB) {
  const Eigen::Vector3d x = X_WB.linear().col(0);
  double yaw = std::atan2(x.y(), x.x());
  yaw = std::fmod(yaw, M_PI);
  if (yaw < 0) yaw += M_PI;
  return yaw;
}

std::vector<BlockInput> scatter_blocks(const ScatterOptions& o) {
  if (o.count < 0 || o.count > 1000) throw std::invalid_argument("ScatterOptions.count: must be 0..1000");
  if (!o.block_size.allFinite() || (o.block_size.array() <= 0).any())
    throw std::invalid_argument("ScatterOptions.block_size: must be positive");
  if (!(o.min_gap >= 0)) throw std::invalid_argument("ScatterOptions.min_gap: must be >= 0");
  if (!(o.reach_min >= 0) || !(o.reach_max >= 0) || (o.reach_max > 0 && o.reach_max <= o.reach_min))
    throw std::invalid_argument("ScatterOptions.reach_min/reach_max: need 0 <= reach_min < reach_max (or reach_max 0)");
  const std::vector<Eigen::AlignedBox2d> regions = o.regions.empty() ? default_scatter_regions() : o.regions;
  std::vector<double> areas;
  for (const auto& r : regions) {
    if (r.isEmpty()) throw std::invalid_argument("ScatterOptions.regions: empty region");
    areas.push_back(r.volume());
  }
  std::mt19937_64 rng(o.seed);
  std::discrete_distribution<int> pick_region(areas.begin(), areas.end());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector2d half = 0.5 * o.block_size.head<2>();

  std::vector<Footprint> placed;
  std::vector<BlockInput> blocks;
  int attempts = 0;
  while (static_cast<int>(blocks.size()) < o.count) {
    if (++attempts > o.max_attempts)
      throw std::runtime_error("scatter_blocks: placed only " + std::to_string(blocks.size()) + " of " +
                               std::to_string(o.count) + " blocks in " + std::to_string(o.max_attempts) + " draws");
    const Eigen::AlignedBox2d& r = regions[pick_region(rng)];
    const Eigen::Vector2d c(r.min().x() + unit(rng) * r.sizes().x(), r.min().y() + unit(rng) * r.sizes().y());
    const double yaw = unit(rng) * M_PI;
    const Footprint f = footprint(c, yaw, half);
    if (!inside(f, r)) continue;
    if (o.reach_max > 0 && !in_annulus(f, o.reach_center, o.reach_min, o.reach_max)) continue;
    bool clear = true;
    for (const Eigen::AlignedBox2d& k : o.keep_out)
      if (touches(f, k)) {
        clear = false;
        break;
      }
    for (const Footprint& p : placed)
      if (overlap(f, p, o.min_gap)) {
        clear = false;
        break;
      }
    if (!clear) continue;
    placed.push_back(f);
    BlockInput b;
    b.id = static_cast<uint32_t>(blocks.size());
    b.size = o.block_size;
    b.X_WB.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    b.X_WB.translation() = Eigen::Vector3d(c.x(), c.y(), o.table_top_z + 0.5 * o.block_size.z());
    blocks.push_back(b);
  }
  return blocks;
}

}  // namespace jenga
