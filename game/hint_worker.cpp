#include "game/hint_worker.h"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>

namespace jenga::game {

namespace {

// the lowest priority an unprivileged thread may take: SCHED_IDLE runs only
// on CPU time nothing else wants; nice 19 where the system refuses it
void lower_priority() {
  sched_param p{};
  p.sched_priority = 0;
  if (pthread_setschedparam(pthread_self(), SCHED_IDLE, &p) == 0) return;
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 19);
}

}  // namespace

HintWorker::HintWorker(const ArmModel& model, const HintWorkerOptions& options) : model_(model), options_(options) {
  const int n = std::max(1, options_.threads);
  for (int i = 0; i < n; ++i) threads_.emplace_back([this] { thread_main(); });
}

HintWorker::~HintWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    ++run_;
  }
  cv_.notify_all();
  done_cv_.notify_all();
  for (std::thread& t : threads_) t.join();
}

uint64_t HintWorker::start(std::shared_ptr<const ForkSource> source, std::vector<uint32_t> blocks) {
  uint64_t run = 0;
  {
    std::lock_guard lock(mutex_);
    run = ++run_;
    source_ = std::move(source);
    blocks_ = std::move(blocks);
    // the longest tries first, so that no thread is left with a long one
    // while the others have nothing to do: a block's try takes about as long
    // as it took on the state before (the tower changes by a block a turn);
    // a block not tried before goes first. The order changes no hint
    order_ = blocks_;
    auto estimate = [this](uint32_t b) {
      const auto it = last_seconds_.find(b);
      return it == last_seconds_.end() ? kMaxHintSeconds : it->second;
    };
    std::stable_sort(order_.begin(), order_.end(),
                     [&](uint32_t a, uint32_t b) { return estimate(a) > estimate(b); });
    next_ = 0;
    cancelled_ = false;
    started_ = std::chrono::steady_clock::now();
    auto set = std::make_shared<HintSet>();
    set->run = run;
    set->state_hash = source_->state_hash;
    set->step = source_->step;
    set->rest_key = source_->rest_key;
    set->blocks = blocks_;
    set->done = blocks_.empty();
    latest_ = std::move(set);
  }
  cv_.notify_all();
  done_cv_.notify_all();
  return run;
}

void HintWorker::cancel() {
  {
    std::lock_guard lock(mutex_);
    if (latest_ && latest_->done) return;
    cancelled_ = true;
    ++run_;  // the tries under way see their run is over
    source_.reset();
    blocks_.clear();
    order_.clear();
    next_ = 0;
  }
  done_cv_.notify_all();
}

std::shared_ptr<const HintSet> HintWorker::latest() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

void HintWorker::set_listener(std::function<void(const std::shared_ptr<const HintSet>&)> listener) {
  std::lock_guard lock(mutex_);
  listener_ = std::move(listener);
}

std::shared_ptr<const HintSet> HintWorker::wait() {
  std::unique_lock lock(mutex_);
  done_cv_.wait(lock, [this] { return stop_ || cancelled_ || !latest_ || latest_->done; });
  return latest_;
}

void HintWorker::thread_main() {
  if (options_.low_priority) lower_priority();
  std::unique_ptr<HintFork> fork;
  const ForkSource* fork_of = nullptr;  // the source `fork` was built from
  std::shared_ptr<const ForkSource> source;
  std::unique_lock lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || (source_ && next_ < order_.size()); });
    if (stop_) return;
    const uint64_t run = run_.load();
    source = source_;
    const uint32_t block = order_[next_++];
    lock.unlock();
    if (fork_of != source.get()) {
      // a world of this thread's own, kept from the run before when that was
      // of the same live world (building one takes 0.17 s)
      if (!fork || !fork->adopt(source)) fork = std::make_unique<HintFork>(model_, source);
      fork_of = source.get();
    }
    const std::optional<Hint> hint = fork->try_block(block, [this, run] { return run_.load() != run; });
    lock.lock();
    if (!hint || run_.load() != run) {
      if (!hint) cancelled_tries_.fetch_add(1);
      continue;
    }
    last_seconds_[block] = hint->sim_seconds;
    auto set = std::make_shared<HintSet>(*latest_);
    set->hints[block] = *hint;
    set->done = set->hints.size() == set->blocks.size();
    set->wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    latest_ = set;
    const auto listener = listener_;
    if (set->done) {
      source_.reset();  // (the forks keep their worlds for the next run)
      done_cv_.notify_all();
    }
    lock.unlock();
    if (listener) listener(set);
    if (set->done) {
      // the fork keeps its world for the next run, not the state it was of
      source.reset();
      fork_of = nullptr;
    }
    lock.lock();
  }
}

}  // namespace jenga::game
