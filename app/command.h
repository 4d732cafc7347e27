// Subcommands of the `jenga` executable register themselves here, one file
// each (app/cmd_*.cpp), so the layers' commands stay independent.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "engine/physics/scene_def.h"

namespace jenga::app {

// exit codes shared by all subcommands
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // the command ran and the answer is "no" (e.g. replay mismatch)
constexpr int kExitBadInput = 2;  // bad arguments or input files
constexpr int kExitUnreachable = 3;  // ik: the pose is out of reach

// adds the subcommand's options to `cmd` and returns what runs it
using CommandSetup = std::function<std::function<int()>(CLI::App& cmd)>;

struct CommandSpec {
  std::string name;
  std::string description;
  int order = 100;  // position in --help
  CommandSetup setup;
};

bool register_command(CommandSpec spec);
const std::vector<CommandSpec>& registered_commands();

// a bad-input error: main prints "jenga <cmd>: <message>" and exits with code 2
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// `count` finite numbers separated by `sep` (e.g. "1280x720", "0.3,0.4,1.2");
// BadInput naming `what` (the option) otherwise
inline std::vector<double> parse_numbers(const std::string& s, char sep, size_t count,
                                         const char* what) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw BadInput(std::string(what) + ": '" + item + "' is not a number");
    }
    if (!std::isfinite(v.back())) throw BadInput(std::string(what) + ": values must be finite");
  }
  if (v.size() != count)
    throw BadInput(std::string(what) + ": expected " + std::to_string(count) + " values");
  return v;
}

// the scene file given with --scene, or the built-in one when `path` is
// empty; BadInput naming the field of a bad file
inline SceneDef scene_or_default(const std::string& path) {
  if (path.empty()) return default_scene_def();
  try {
    return load_scene_def(path);
  } catch (const SceneError& e) {
    throw BadInput(std::string("--scene: ") + e.what());
  }
}

}  // namespace jenga::app
