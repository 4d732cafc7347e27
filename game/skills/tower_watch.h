// Watching the tower while the arms act on it (issue 17), as careful players
// and real Jenga robots do: every block but the ones in play is compared with
// where it lay when the watch was (re)armed; a block that slid or tilted
// more than a few millimetres or degrees means the tower is being disturbed,
// and the skill stops and backs off before it falls.
//
// The poses come from physics: they stand in for what a tracking camera on a
// real robot would report (docs/design.md, "Watching the tower").
#pragma once

#include <cstdint>
#include <map>
#include <set>

#include "engine/physics/world.h"

namespace jenga::game {

// the most a block moved since the watch was armed
struct Disturbance {
  uint32_t block = 0;
  double moved = 0.0;  // m its centre travelled
  double tilt = 0.0;   // rad its up axis turned
  bool any() const { return moved > 0.0 || tilt > 0.0; }
};

// how far is too far
struct WatchLimits {
  double moved = 0.004;  // m: a block slid by 4 mm (the tolerances rock one by under 1 mm)
  double tilt = 0.05;    // rad (about 3 degrees)
};

class TowerWatch {
 public:
  // every block of the world but `ignore` (the block in play, the one held)
  // is watched from where it lies now
  void arm(const World& world, const std::set<uint32_t>& ignore);
  void ignore(uint32_t block) { reference_.erase(block); }
  bool armed() const { return !reference_.empty(); }
  // the worst block now, each of moved and tilt judged as a fraction of its limit
  Disturbance worst(const World& world, const WatchLimits& limits = {}) const;
  // the blocks whose centre has travelled more than `moved` (m) since then
  std::set<uint32_t> moved_more_than(const World& world, double moved) const;
  // whether `d` goes past the limits
  static bool too_much(const Disturbance& d, const WatchLimits& limits = {}) {
    return d.moved > limits.moved || d.tilt > limits.tilt;
  }

 private:
  std::map<uint32_t, Eigen::Isometry3d> reference_;
};

}  // namespace jenga::game
