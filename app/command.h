// Subcommands of the `jenga` executable register themselves here, one file
// each (app/cmd_*.cpp), so the layers' commands stay independent.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace jenga::app {

// exit codes shared by all subcommands
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;     // the command ran and the answer is "no" (e.g. replay mismatch)
constexpr int kExitBadInput = 2;    // bad arguments or input files
constexpr int kExitUnreachable = 3; // ik: the pose is out of reach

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

}  // namespace jenga::app
