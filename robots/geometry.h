// Small geometry shared by the layers above (header-only, Eigen only): the
// slab test that both the physics' ray pick and the renderer's pixel pick use.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

namespace jenga {

// where a line crosses a box: inside it for t in [t_enter, t_exit]
struct SlabCrossing {
  double t_enter = -std::numeric_limits<double>::infinity();
  double t_exit = std::numeric_limits<double>::infinity();
  // the face entered at t_enter: outward normal enter_sign * e_{enter_axis}
  // (-1 when the direction is zero: the line never enters through a face)
  int enter_axis = -1;
  double enter_sign = 0.0;
};

// Kay & Kajiya's slabs (1986): the line o + t d, t over all reals, against the
// axis-aligned box |x_k| <= half_k centred at the origin (so o and d are in the
// box frame); nothing if the line misses it. Callers pick the t that count: a
// ray from o has t >= 0.
inline std::optional<SlabCrossing> line_box_slabs(const Eigen::Vector3d& o,
                                                  const Eigen::Vector3d& d,
                                                  const Eigen::Vector3d& half) {
  SlabCrossing c;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {  // parallel to this slab: inside it or a miss
      if (std::abs(o[k]) > half[k]) return std::nullopt;
      continue;
    }
    double t0 = (-half[k] - o[k]) / d[k], t1 = (half[k] - o[k]) / d[k];
    double sign = -1.0;  // entering through the -k face
    if (t0 > t1) {
      std::swap(t0, t1);
      sign = 1.0;
    }
    if (t0 > c.t_enter) {
      c.t_enter = t0;
      c.enter_axis = k;
      c.enter_sign = sign;
    }
    c.t_exit = std::min(c.t_exit, t1);
    if (c.t_enter > c.t_exit) return std::nullopt;
  }
  return c;
}

}  // namespace jenga
