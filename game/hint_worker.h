// The hints' background worker (issue 20): threads that try the legal blocks
// of one state in forks of the physics (game/hints.h) while the game goes on.
//
// A run is started on a fork source (taken on the game's thread between
// turns) and a list of blocks; each thread builds its own fork and takes the
// next untried block until none is left. Starting a run cancels the one under
// way: its forks stop within 50 steps and its hints are dropped, never mixed
// into the next run's. Every set of hints names the state it was computed
// from (its state hash and step), so that a reader can check it against the
// state it shows.
//
// The threads run at the lowest priority the system gives without privileges
// (SCHED_IDLE, else nice 19): they take the CPU the live simulation and the
// renderer leave, and the number of threads bounds their share.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "game/hints.h"

namespace jenga::game {

// the hints of one state, as far as they have come
struct HintSet {
  uint64_t run = 0;         // which run of the worker (1, 2, ...)
  uint64_t state_hash = 0;  // the live world's state hash they are of
  uint64_t step = 0;        // the live world's step when forked
  uint64_t rest_key = 0;    // the live world's rest key (World::rest_key) when forked
  std::vector<uint32_t> blocks;   // the blocks to try, in order
  std::map<uint32_t, Hint> hints; // those tried so far
  bool done = false;              // every block tried
  double wall_seconds = 0.0;      // from the start of the run to its latest hint
};

struct HintWorkerOptions {
  int threads = 2;            // forks at once
  bool low_priority = true;   // SCHED_IDLE (or nice 19): the live game first
};

class HintWorker {
 public:
  HintWorker(const ArmModel& model, const HintWorkerOptions& options = {});
  ~HintWorker();  // cancels the run under way and joins the threads
  HintWorker(const HintWorker&) = delete;
  HintWorker& operator=(const HintWorker&) = delete;

  // a run over `blocks` from `source`, cancelling the one under way; returns its number
  uint64_t start(std::shared_ptr<const ForkSource> source, std::vector<uint32_t> blocks);
  // stops the run under way; latest() keeps what it had (not done)
  void cancel();
  // the latest run's hints (nullptr before the first run); never a mix of runs
  std::shared_ptr<const HintSet> latest() const;
  // called on a worker thread after each hint of the current run (the set
  // as it now is); must not call back into the worker's start or cancel
  void set_listener(std::function<void(const std::shared_ptr<const HintSet>&)> listener);
  // waits until the latest run is done or cancelled, and returns its set
  std::shared_ptr<const HintSet> wait();
  int threads() const { return static_cast<int>(threads_.size()); }
  // forks abandoned mid-try because their run was cancelled (tests, logs)
  uint64_t cancelled_tries() const { return cancelled_tries_.load(); }

 private:
  void thread_main();

  const ArmModel& model_;
  HintWorkerOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable cv_, done_cv_;
  std::shared_ptr<const ForkSource> source_;
  std::vector<uint32_t> blocks_;
  std::vector<uint32_t> order_;  // blocks_ in the order they are handed out
  size_t next_ = 0;              // the next index of order_ to hand out
  std::map<uint32_t, double> last_seconds_;  // each block's latest try, simulated s
  std::atomic<uint64_t> run_{0};
  bool stop_ = false, cancelled_ = false;
  std::chrono::steady_clock::time_point started_;
  std::shared_ptr<const HintSet> latest_;
  std::function<void(const std::shared_ptr<const HintSet>&)> listener_;
  std::atomic<uint64_t> cancelled_tries_{0};
  std::vector<std::thread> threads_;
};

}  // namespace jenga::game
