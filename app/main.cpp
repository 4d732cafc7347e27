// `jenga`: the one executable. Subcommands live in app/cmd_*.cpp.
#include <algorithm>
#include <iostream>
#include <memory>

#include "app/command.h"

namespace jenga::app {

namespace {
std::vector<CommandSpec>& registry() {
  static std::vector<CommandSpec> commands;
  return commands;
}
}  // namespace

bool register_command(CommandSpec spec) {
  registry().push_back(std::move(spec));
  return true;
}
const std::vector<CommandSpec>& registered_commands() { return registry(); }

}  // namespace jenga::app

int main(int argc, char** argv) {
  using namespace jenga::app;
  CLI::App app{"jenga: two UR3 arms play Jenga in an ODE simulation, served to a browser"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "jenga 0.1.0");

  auto commands = registered_commands();
  std::stable_sort(commands.begin(), commands.end(),
                   [](const CommandSpec& a, const CommandSpec& b) { return a.order < b.order; });
  std::vector<std::pair<CLI::App*, std::function<int()>>> runners;
  for (const CommandSpec& spec : commands) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.description);
    runners.emplace_back(sub, spec.setup(*sub));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  for (auto& [sub, run] : runners) {
    if (!sub->parsed()) continue;
    try {
      return run();
    } catch (const BadInput& e) {
      std::cerr << "jenga " << sub->get_name() << ": " << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "jenga " << sub->get_name() << ": error: " << e.what() << "\n";
      return kExitFailure;
    }
  }
  return kExitBadInput;
}
