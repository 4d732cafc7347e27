// A JSON walker that keeps the path of the current field, so that every error
// names the file and the field ("ur3.json: joints[1].axis: not a unit vector",
// "scene.json: physics.dt: must be positive"). One reader for every data file:
// the arm model (robots/model_io.cpp) and the scene and scripts (engine/physics).
//
// Header-only over nlohmann-json: only IO code includes it (jenga_robots_io and
// engine/physics, which link nlohmann-json); jenga_robots stays Eigen-only.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

namespace jenga {

// Error: the exception thrown on a bad field, constructible from its message
template <typename Error>
class JsonReader {
 public:
  JsonReader(const nlohmann::json& j, std::string source, std::string path)
      : j_(j), source_(std::move(source)), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(source_ + ": " + (path_.empty() ? "(root)" : path_) + ": " + what);
  }
  const std::string& path() const { return path_; }
  const nlohmann::json& raw() const { return j_; }

  bool has(const std::string& key) const { return j_.is_object() && j_.contains(key); }
  JsonReader at(const std::string& key) const {
    if (!j_.is_object()) fail("expected an object");
    auto it = j_.find(key);
    if (it == j_.end()) JsonReader(j_, source_, child(key)).fail("missing field");
    return JsonReader(*it, source_, child(key));
  }
  JsonReader at(size_t i) const {
    return JsonReader(j_.at(i), source_, path_ + "[" + std::to_string(i) + "]");
  }
  size_t array_size() const {
    if (!j_.is_array()) fail("expected an array");
    return j_.size();
  }

  double number() const {
    if (!j_.is_number()) fail("expected a number");
    const double v = j_.template get<double>();
    if (!std::isfinite(v)) fail("not a finite number");
    return v;
  }
  double positive() const {
    const double v = number();
    if (!(v > 0.0)) fail("must be positive (got " + std::to_string(v) + ")");
    return v;
  }
  double non_negative() const {
    const double v = number();
    if (v < 0.0) fail("must not be negative (got " + std::to_string(v) + ")");
    return v;
  }
  int integer(int lo, int hi) const {
    const double v = number();
    if (v != std::floor(v) || v < lo || v > hi)
      fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<int>(v);
  }
  bool boolean() const {
    if (!j_.is_boolean()) fail("expected true or false");
    return j_.template get<bool>();
  }
  std::string string() const {
    if (!j_.is_string()) fail("expected a string");
    return j_.template get<std::string>();
  }
  Eigen::VectorXd vector(size_t n) const {
    if (array_size() != n)
      fail("expected " + std::to_string(n) + " numbers, got " + std::to_string(j_.size()));
    Eigen::VectorXd v(n);
    for (size_t i = 0; i < n; ++i) v[static_cast<Eigen::Index>(i)] = at(i).number();
    return v;
  }
  Eigen::Vector3d vec3() const { return vector(3); }
  // a rigid transform as 4 rows of 4 numbers, last row 0 0 0 1
  Eigen::Isometry3d pose4x4() const {
    if (array_size() != 4) fail("expected a 4x4 matrix (4 rows)");
    Eigen::Matrix4d m;
    for (size_t r = 0; r < 4; ++r) {
      const JsonReader row = at(r);
      if (row.array_size() != 4) row.fail("expected 4 numbers");
      for (size_t c = 0; c < 4; ++c)
        m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = row.at(c).number();
    }
    const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0.0)
      fail("rotation part is not orthonormal");
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 0.0) fail("last row must be 0 0 0 1");
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = R;
    X.translation() = m.topRightCorner<3, 1>();
    return X;
  }

  // optional fields keep the default when absent
  void read(const std::string& key, double& out) const {
    if (has(key)) out = at(key).number();
  }
  void read_positive(const std::string& key, double& out) const {
    if (has(key)) out = at(key).positive();
  }
  void read_non_negative(const std::string& key, double& out) const {
    if (has(key)) out = at(key).non_negative();
  }
  void read_int(const std::string& key, int& out, int lo, int hi) const {
    if (has(key)) out = at(key).integer(lo, hi);
  }

 private:
  std::string child(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  const nlohmann::json& j_;
  std::string source_;
  std::string path_;
};

}  // namespace jenga
