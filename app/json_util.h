// JSON helpers for CLI output.
#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace jenga::app {

// 4x4 row-major matrix as nested arrays
inline nlohmann::json to_json(const Eigen::Isometry3d& X) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(X.matrix()(r, c));
    rows.push_back(row);
  }
  return rows;
}

template <typename Derived>
nlohmann::json to_json_vector(const Eigen::MatrixBase<Derived>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

}  // namespace jenga::app
