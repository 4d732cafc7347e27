// A JSON walker that keeps the path of the current field, so that every
// error names it ("scene.json: physics.dt: must be positive"). Internal to
// engine/physics (the same idea as robots/model_io.cpp's reader).
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/physics/scene_def.h"

namespace jenga::physics_detail {

class JsonReader {
 public:
  JsonReader(const nlohmann::json& j, std::string source, std::string path)
      : j_(j), source_(std::move(source)), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw SceneError(source_ + ": " + (path_.empty() ? "(root)" : path_) + ": " + what);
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
    const double v = j_.get<double>();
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
    return j_.get<bool>();
  }
  std::string string() const {
    if (!j_.is_string()) fail("expected a string");
    return j_.get<std::string>();
  }
  Eigen::VectorXd vector(size_t n) const {
    if (array_size() != n)
      fail("expected " + std::to_string(n) + " numbers, got " + std::to_string(j_.size()));
    Eigen::VectorXd v(n);
    for (size_t i = 0; i < n; ++i) v[static_cast<Eigen::Index>(i)] = at(i).number();
    return v;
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

}  // namespace jenga::physics_detail
