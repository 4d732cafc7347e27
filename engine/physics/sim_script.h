// A small timed script of arm commands, so a user (`jenga sim --script`) and
// the tests can drive the World without the game. JSON, a list of:
//   {"t": 0.5, "arm": "pusher", "q": [6 rad], "duration": 2.0}
//      move the joint reference from where it is to q over `duration` s
//      (smoothstep profile, qd_ref its derivative; duration 0 = a step)
//   {"t": 3.0, "arm": "stacker", "suction": true}
// Commands take effect at the first step whose start time is >= t.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/physics/world.h"

namespace jenga {

struct ScriptCommand {
  double t = 0.0;  // s
  ArmId arm = ArmId::kPusher;
  std::optional<JointVector> q;  // joint target
  double duration = 0.0;         // s, of the move to q
  std::optional<bool> suction;
};

struct SimScript {
  std::vector<ScriptCommand> commands;  // sorted by t (stable)
};

// throws SceneError naming the entry and field, e.g. "s.json: [2].q: ..."
SimScript parse_sim_script(const std::string& json_text, const std::string& source,
                           const ArmModel& model);
SimScript load_sim_script(const std::string& path, const ArmModel& model);

// plays a script into a World, one call before each step
class ScriptPlayer {
 public:
  explicit ScriptPlayer(SimScript script) : script_(std::move(script)) {}
  // applies the commands due at world.time() and the moves in progress
  void apply(World& world);
  bool done() const;

 private:
  struct Move {
    JointVector from, to;
    double t0 = 0.0, duration = 0.0;
    bool active = false;
  };
  SimScript script_;
  size_t next_ = 0;
  std::array<Move, kNumArms> moves_{};
};

}  // namespace jenga
