// Capture / restore / hash and the step guard.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "engine/physics/sim_script.h"
#include "engine/physics/world.h"
#include "robots/model_io.h"

// ODE's random numbers (engine/physics/world.cpp gives each thread its seed)
extern "C" {
unsigned long dRandGetSeed();
void dRandSetSeed(unsigned long s);
int dRandInt(int n);
}

namespace jenga {
namespace {

TowerDef small_tower() {
  TowerDef t;
  t.levels = 6;
  return t;
}

// a script that moves both arms while the tower sleeps, so arms, sleeping
// and waking all take part
SimScript moving_script(const World& w) {
  SimScript s;
  JointVector q = w.joint_state(ArmId::kPusher).q_ref;
  q[0] += 0.3;
  q[2] -= 0.2;
  s.commands.push_back({0.0, ArmId::kPusher, q, 0.6, std::nullopt});
  JointVector q2 = w.joint_state(ArmId::kStacker).q_ref;
  q2[1] += 0.2;
  s.commands.push_back({0.1, ArmId::kStacker, q2, 0.5, std::nullopt});
  s.commands.push_back({0.2, ArmId::kStacker, std::nullopt, 0.0, true});
  return s;
}

uint64_t run(int steps) {
  const SceneDef scene = default_scene_def();
  World w(default_arm_model(), scene, small_tower());
  ScriptPlayer player(moving_script(w));
  for (int i = 0; i < steps; ++i) {
    player.apply(w);
    w.step();
  }
  return w.state_hash();
}

TEST(WorldState, SameScriptTwiceGivesTheSameHash) {
  const uint64_t a = run(500);
  const uint64_t b = run(500);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, run(499));
}

TEST(WorldState, WorldsSteppingOnTwoThreadsAtOnceGiveTheirSerialHashes) {
  // QuickStep draws random numbers: with one seed for the process, two worlds
  // stepping at once would take each other's draws
  const uint64_t serial = run(1500);
  uint64_t a = 0, b = 0;
  std::thread ta([&a] { a = run(1500); });
  std::thread tb([&b] { b = run(1500); });
  ta.join();
  tb.join();
  EXPECT_EQ(a, serial);
  EXPECT_EQ(b, serial);
}

TEST(WorldState, OdesRandomSeedBelongsToTheThread) {
  dRandSetSeed(12345);
  unsigned long other_before = 0, other_after = 0;
  std::thread t([&] {
    other_before = dRandGetSeed();
    dRandSetSeed(777);
    (void)dRandInt(1000);  // ODE's own function draws from this thread's seed
    other_after = dRandGetSeed();
  });
  t.join();
  EXPECT_EQ(other_before, 0u);  // a new thread starts from ODE's initial seed
  EXPECT_EQ(other_after, (777u * 1664525u + 1013904223u) & 0xffffffffu);
  EXPECT_EQ(dRandGetSeed(), 12345u);  // untouched by the other thread
  (void)dRandInt(10);
  EXPECT_EQ(dRandGetSeed(), (12345u * 1664525u + 1013904223u) & 0xffffffffu);
}

TEST(WorldState, RestoreThenStepReproducesTheOriginalRun) {
  const SceneDef scene = default_scene_def();
  World w(default_arm_model(), scene, small_tower());
  ScriptPlayer player(moving_script(w));
  for (int i = 0; i < 200; ++i) {
    player.apply(w);
    w.step();
  }
  const WorldState saved = w.capture();
  const ScriptPlayer saved_player = player;
  std::vector<uint64_t> original;
  for (int i = 0; i < 300; ++i) {
    player.apply(w);
    w.step();
    original.push_back(w.state_hash());
  }
  w.restore(saved);
  player = saved_player;
  for (int i = 0; i < 300; ++i) {
    player.apply(w);
    w.step();
    ASSERT_EQ(w.state_hash(), original[static_cast<size_t>(i)]) << "first difference at step " << i;
  }
}

TEST(WorldState, RestoreIntoAFreshWorldReproducesTheRun) {
  const SceneDef scene = default_scene_def();
  World a(default_arm_model(), scene, small_tower());
  a.step(100);
  const WorldState s = a.capture();
  a.step(200);
  World b(default_arm_model(), scene, small_tower());
  b.restore(s);
  b.step(200);
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

TEST(WorldState, RestoreRejectsForeignOrNonFiniteStates) {
  const SceneDef scene = default_scene_def();
  World w(default_arm_model(), scene, small_tower());
  WorldState s = w.capture();
  s.blocks.pop_back();
  EXPECT_THROW(w.restore(s), std::invalid_argument);
  s = w.capture();
  s.blocks[3].pos[2] = std::nan("");
  try {
    w.restore(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("blocks[3]"), std::string::npos) << e.what();
  }
}

TEST(WorldState, GuardRestoresTheLastGoodStateWhenABodyExplodes) {
  const SceneDef scene = default_scene_def();
  World w(default_arm_model(), scene, small_tower());
  w.step(10);
  const WorldState last_good = w.capture();  // also the guard's fallback
  const uint64_t good = w.state_hash();
  // a block flung far beyond any real speed: the guard's business
  WorldState bad = last_good;
  bad.blocks[5].lvel = {1e4, 0.0, 0.0};
  bad.blocks[5].enabled = true;
  w.restore(bad);
  w.step();
  ASSERT_EQ(w.guard_events().size(), 1u);
  EXPECT_EQ(w.guard_events()[0].body, "block 5");
  EXPECT_EQ(w.state_hash(), good);  // back where it was
  EXPECT_EQ(w.step_count(), last_good.step);
  w.step(10);
  EXPECT_EQ(w.guard_events().size(), 1u);
}

TEST(WorldState, AFallbackTakenFromAnotherWorldIsWhereItsGuardFallsBack) {
  // a fork: another world, given the live world's state and its fallback
  const SceneDef scene = default_scene_def();
  World live(default_arm_model(), scene, small_tower());
  live.step(10);
  live.capture();  // the guard's fallback
  const uint64_t fallback_hash = live.state_hash();
  live.step(7);    // the state forked, later than the fallback
  World fork(default_arm_model(), scene, small_tower());
  WorldState bad = live.peek();
  bad.blocks[5].lvel = {1e4, 0.0, 0.0};
  bad.blocks[5].enabled = true;
  fork.restore(bad);
  fork.set_guard_fallback(live.guard_fallback());
  fork.step();
  ASSERT_EQ(fork.guard_events().size(), 1u);
  EXPECT_EQ(fork.state_hash(), fallback_hash);  // where the live world's guard would have gone
  EXPECT_EQ(fork.step_count(), 10u);
  // a fallback of another world is refused, naming the counts
  WorldState foreign = live.guard_fallback();
  foreign.blocks.pop_back();
  try {
    fork.set_guard_fallback(foreign);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("guard fallback"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace jenga
