// The hints' background worker (game/hint_worker.h): its hints are the
// forks' own, a run never mixes with another, and cancelling it leaves the
// live game as a game without hints.
#include "game/hint_worker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>

#include "robots/model_io.h"

namespace jenga::game {
namespace {

GameOptions six_levels(uint64_t seed) {
  GameOptions o;
  o.levels = 6;
  o.seed = seed;
  return o;
}

HintWorkerOptions normal_priority(int threads) {
  HintWorkerOptions o;
  o.threads = threads;
  o.low_priority = false;
  return o;
}

TEST(HintWorker, ItsHintsAreTheForksOwn) {
  Game g(default_arm_model(), default_scene_def(), six_levels(6061));
  const std::vector<uint32_t> blocks = {3, 4, 7, 9};
  HintWorker worker(default_arm_model(), normal_priority(2));
  const uint64_t run = worker.start(fork_source(g), blocks);
  const auto set = worker.wait();
  ASSERT_TRUE(set);
  EXPECT_EQ(set->run, run);
  ASSERT_TRUE(set->done);
  EXPECT_EQ(set->state_hash, g.world().state_hash());
  EXPECT_EQ(set->rest_key, g.world().rest_key());
  ASSERT_EQ(set->hints.size(), blocks.size());
  HintFork fork(default_arm_model(), g);
  for (const uint32_t b : blocks) {
    const auto h = fork.try_block(b);
    ASSERT_TRUE(h);
    const Hint& w = set->hints.at(b);
    EXPECT_EQ(w.prediction, h->prediction) << "block " << b;
    EXPECT_EQ(w.peak_force, h->peak_force) << "block " << b;  // two threads, each its own world: exact
    EXPECT_EQ(w.moved, h->moved) << "block " << b;
    EXPECT_EQ(w.sim_seconds, h->sim_seconds) << "block " << b;
  }
}

TEST(HintWorker, ANewRunCancelsTheOldAndNeverMixesWithIt) {
  Game g(default_arm_model(), default_scene_def(), six_levels(7177));
  HintWorker worker(default_arm_model(), normal_priority(2));
  const uint64_t first = worker.start(fork_source(g), legal_blocks(g));
  const uint64_t first_hash = g.world().state_hash();
  // the tower changes (a turn), and the worker is asked again before the first run is done
  ASSERT_FALSE(g.select(4));
  g.run_turn(static_cast<uint64_t>(120.0 / g.world().dt()));
  ASSERT_FALSE(g.busy());
  ASSERT_NE(g.world().state_hash(), first_hash);
  const uint64_t second = worker.start(fork_source(g), {9, 10});
  EXPECT_GT(second, first);
  const auto set = worker.wait();
  EXPECT_EQ(set->run, second);
  EXPECT_EQ(set->state_hash, g.world().state_hash());
  ASSERT_TRUE(set->done);
  ASSERT_EQ(set->hints.size(), 2u);
  for (const auto& [block, h] : set->hints) EXPECT_TRUE(block == 9 || block == 10);
  // and they are the new state's: a fork of it says the same
  HintFork fork(default_arm_model(), g);
  for (const uint32_t b : {9u, 10u}) EXPECT_EQ(fork.try_block(b)->peak_force, set->hints.at(b).peak_force);
  EXPECT_EQ(worker.latest()->run, second);
}

TEST(HintWorker, CancellingMidRunLeavesTheLiveGameAsOneWithoutHints) {
  const GameOptions o = six_levels(8293);
  Game live(default_arm_model(), default_scene_def(), o);
  Game twin(default_arm_model(), default_scene_def(), o);  // never forked
  for (int i = 0; i < 50; ++i) live.step(), twin.step();
  {
    HintWorker worker(default_arm_model(), normal_priority(2));
    std::atomic<int> heard{0};
    worker.set_listener([&](const std::shared_ptr<const HintSet>&) { ++heard; });
    worker.start(fork_source(live), legal_blocks(live));
    // the live game plays on while the forks run, then the run is cancelled
    ASSERT_FALSE(live.select(10));
    ASSERT_FALSE(twin.select(10));
    for (int i = 0; i < 400; ++i) live.step(), twin.step();
    worker.cancel();
    const auto set = worker.latest();
    EXPECT_FALSE(set->done);
    EXPECT_LT(set->hints.size(), set->blocks.size());
  }
  for (int i = 0; i < 1500; ++i) live.step(), twin.step();
  EXPECT_EQ(live.world().state_hash(), twin.world().state_hash());
  EXPECT_EQ(live.world().step_count(), twin.world().step_count());
}

TEST(HintWorker, TheLookaheadChoiceIsACleanBlockWhenThereIsOne) {
  Game g(default_arm_model(), default_scene_def(), six_levels(6061));
  std::map<uint32_t, Hint> hints;
  for (const uint32_t b : legal_blocks(g)) {
    Hint h;
    h.block = b;
    h.prediction = Prediction::kTight;
    hints[b] = h;
  }
  // every block tight but one clean: the last of the honest ranking
  const uint32_t clean = g.autoplay_candidates().back().block;
  hints[clean].prediction = Prediction::kClean;
  EXPECT_EQ(lookahead_choice(g, hints), clean);
  // falls is chosen last of all
  hints[clean].prediction = Prediction::kFalls;
  const auto choice = lookahead_choice(g, hints);
  ASSERT_TRUE(choice);
  EXPECT_NE(*choice, clean);
  EXPECT_EQ(hints.at(*choice).prediction, Prediction::kTight);
}

// a try from a fork kept from the run before says what a new fork says
void expect_fresh_fork_agrees(const Game& g, const HintSet& set) {
  HintFork fork(default_arm_model(), g);
  for (const auto& [b, w] : set.hints) {
    const auto h = fork.try_block(b);
    ASSERT_TRUE(h);
    EXPECT_EQ(w.prediction, h->prediction) << "block " << b;
    EXPECT_EQ(w.peak_force, h->peak_force) << "block " << b;
    EXPECT_EQ(w.moved, h->moved) << "block " << b;
    EXPECT_EQ(w.sim_seconds, h->sim_seconds) << "block " << b;
  }
}

TEST(HintWorker, AForkKeepsItsWorldForTheSameGameOnly) {
  Game g(default_arm_model(), default_scene_def(), six_levels(5347));
  Game other(default_arm_model(), default_scene_def(), six_levels(5348));
  HintFork fork(default_arm_model(), g);
  EXPECT_FALSE(fork.adopt(fork_source(other)));  // another live world: nothing changes
  EXPECT_EQ(fork.state_hash(), g.world().state_hash());
  ASSERT_FALSE(g.select(4));
  g.run_turn(static_cast<uint64_t>(120.0 / g.world().dt()));
  ASSERT_FALSE(g.busy());
  EXPECT_TRUE(fork.adopt(fork_source(g)));
  EXPECT_EQ(fork.state_hash(), g.world().state_hash());

  // one thread: the world of the first run is used for the second (a turn
  // later) and not for a third of another game
  HintWorker worker(default_arm_model(), normal_priority(1));
  Game h(default_arm_model(), default_scene_def(), six_levels(5349));
  worker.start(fork_source(h), {3, 7});
  worker.wait();
  ASSERT_FALSE(h.select(4));
  h.run_turn(static_cast<uint64_t>(120.0 / h.world().dt()));
  ASSERT_FALSE(h.busy());
  worker.start(fork_source(h), {9, 10});
  const auto second = worker.wait();
  ASSERT_TRUE(second->done);
  expect_fresh_fork_agrees(h, *second);
  worker.start(fork_source(other), {9, 10});
  const auto third = worker.wait();
  ASSERT_TRUE(third->done);
  EXPECT_EQ(third->state_hash, other.world().state_hash());
  expect_fresh_fork_agrees(other, *third);
}

TEST(HintWorker, TheLongestTriesOfTheStateBeforeGoFirst) {
  Game g(default_arm_model(), default_scene_def(), six_levels(5351));
  std::vector<uint32_t> blocks = legal_blocks(g);
  blocks.resize(std::min<size_t>(blocks.size(), 6));
  std::mutex m;
  std::condition_variable cv;
  // one thread: the order each run's blocks were handed out (a run's last
  // call may come after wait() has returned: each call names its run)
  std::map<uint64_t, std::vector<uint32_t>> heard;
  HintWorker worker(default_arm_model(), normal_priority(1));  // (joined before what its listener uses goes)
  worker.set_listener([&](const std::shared_ptr<const HintSet>& set) {
    std::lock_guard lock(m);
    std::vector<uint32_t>& order = heard[set->run];
    for (const auto& [b, h] : set->hints)
      if (std::find(order.begin(), order.end(), b) == order.end()) order.push_back(b);
    cv.notify_all();
  });
  const uint64_t first_run = worker.start(fork_source(g), blocks);
  const auto first = worker.wait();
  ASSERT_TRUE(first->done);
  std::vector<uint32_t> expected = blocks;
  std::stable_sort(expected.begin(), expected.end(), [&](uint32_t a, uint32_t b) {
    return first->hints.at(a).sim_seconds > first->hints.at(b).sim_seconds;
  });
  ASSERT_NE(expected, blocks);  // (the tries differ in length)
  const uint64_t second_run = worker.start(fork_source(g), blocks);
  const auto second = worker.wait();
  ASSERT_TRUE(second->done);
  EXPECT_EQ(second->blocks, blocks);  // the set still lists them as given
  std::unique_lock lock(m);
  cv.wait(lock, [&] { return heard[second_run].size() == blocks.size(); });  // its last call
  EXPECT_EQ(heard[first_run], blocks);  // nothing known yet: as given
  EXPECT_EQ(heard[second_run], expected);
}

}  // namespace
}  // namespace jenga::game
