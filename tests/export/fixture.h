// A short recorded session for the export tests, made at test time by the
// game itself: an 8-level tower, a player's selection and 1.2 s of the turn
// (the arms moving), hashes every 100 steps, closed cleanly.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "engine/imaging/image.h"
#include "game/game.h"
#include "robots/model_io.h"

namespace jenga::test {

constexpr int kFixtureSteps = 600;  // 1.2 s at dt 2 ms

inline std::string record_fixture(const std::string& path) {
  game::GameOptions o;
  o.levels = 8;
  o.seed = 3;
  o.hash_every = 100;
  o.record_path = path;
  game::Game g(default_arm_model(), default_scene_def(), o);
  for (int i = 0; i < 50; ++i) g.step();
  const auto refused = g.select(10);
  if (refused) throw std::runtime_error("fixture: block 10 refused: " + refused->message);
  while (g.world().step_count() < kFixtureSteps) g.step();
  g.close_session();
  return path;
}

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "jenga_export_XXXXXX").string();
    path = mkdtemp(tmpl.data());
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
  // the names in the directory, sorted
  std::vector<std::string> names() const {
    std::vector<std::string> v;
    for (const auto& e : std::filesystem::directory_iterator(path))
      v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }
};

inline double mean_abs_diff(const Image& a, const Image& b) {
  double sum = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  return sum / static_cast<double>(a.rgb.size());
}

}  // namespace jenga::test
