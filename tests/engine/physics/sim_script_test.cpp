#include "engine/physics/sim_script.h"

#include <gtest/gtest.h>

#include "robots/model_io.h"

namespace jenga {
namespace {

template <typename F>
void expect_error_naming(F&& f, const std::string& field) {
  try {
    f();
    FAIL() << "no error, expected one naming " << field;
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(SimScript, ParsesAndSortsCommands) {
  const SimScript s = parse_sim_script(
      R"([{"t": 1.0, "arm": "stacker", "suction": true},
          {"t": 0.5, "arm": "pusher", "q": [0, 0, 0, 0, 0, 0], "duration": 2}])",
      "s.json", default_arm_model());
  ASSERT_EQ(s.commands.size(), 2u);
  EXPECT_EQ(s.commands[0].arm, ArmId::kPusher);
  EXPECT_DOUBLE_EQ(s.commands[0].duration, 2.0);
  EXPECT_TRUE(*s.commands[1].suction);
}

TEST(SimScript, MalformedScriptsNameTheField) {
  const ArmModel& m = default_arm_model();
  expect_error_naming([&] { parse_sim_script("[{", "s.json", m); }, "not valid JSON");
  expect_error_naming([&] { parse_sim_script(R"({"t": 1})", "s.json", m); }, "expected an array");
  expect_error_naming(
      [&] { parse_sim_script(R"([{"arm": "pusher", "suction": true}])", "s.json", m); }, "[0].t");
  expect_error_naming(
      [&] { parse_sim_script(R"([{"t": 0, "arm": "left", "suction": true}])", "s.json", m); },
      "[0].arm");
  expect_error_naming(
      [&] { parse_sim_script(R"([{"t": 0, "arm": "pusher", "q": [1, 2]}])", "s.json", m); },
      "[0].q");
  expect_error_naming(
      [&] {
        parse_sim_script(R"([{"t": 0, "arm": "pusher", "q": [0, 0, 99, 0, 0, 0]}])", "s.json", m);
      },
      "[0].q[2]");
  expect_error_naming(
      [&] { parse_sim_script(R"([{"t": -1, "arm": "pusher", "suction": true}])", "s.json", m); },
      "[0].t");
  expect_error_naming([&] { parse_sim_script(R"([{"t": 0, "arm": "pusher"}])", "s.json", m); },
                      "[0]");
}

TEST(SimScript, PlayerMovesTheReferenceSmoothly) {
  TowerDef none;
  none.levels = 0;
  World w(default_arm_model(), default_scene_def(), none);
  JointVector q = w.joint_state(ArmId::kPusher).q_ref;
  const JointVector q0 = q;
  q[0] += 0.2;
  SimScript s;
  s.commands.push_back({0.1, ArmId::kPusher, q, 0.5, std::nullopt});
  ScriptPlayer p(s);
  while (!p.done()) {
    p.apply(w);
    w.step();
  }
  w.step(100);
  // tracking error at rest, see arm_rig_test
  constexpr double kAtRest = 1e-3;  // rad
  EXPECT_NEAR(w.joint_state(ArmId::kPusher).q[0], q0[0] + 0.2, kAtRest);
  EXPECT_NEAR(w.time(), 0.6 + 100 * w.dt(), 2 * w.dt());
}

}  // namespace
}  // namespace jenga
