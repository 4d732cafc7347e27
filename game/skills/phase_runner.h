// The phase machine every skill runs on (a turn's push, take and place, and
// the build): which phase is under way, when it began, the log of the phases
// entered, and the wait for the other arm. A skill's `enter` begins a phase
// here and then plans its motion; a plan that would meet the other arm's
// motion waits, and the phase is planned again, as the same phase, once the
// other arm rests. The runner plans nothing itself: it is the bookkeeping the
// skills shared when each was a switch of its own.
#pragma once

#include <utility>
#include <vector>

namespace jenga::game {

template <class Phase>
class PhaseRunner {
 public:
  // when each phase began (s simulated), in order (TurnResult::phases)
  using Log = std::vector<std::pair<Phase, double>>;

  // starts in `initial`, unlogged; each phase entered is logged into `log`
  // (nullptr: the runner keeps its own)
  explicit PhaseRunner(Phase initial, Log* log = nullptr) : phase_(initial), log_(log ? log : &own_log_) {}
  // (the log may point into the owner: never copied along with it)
  PhaseRunner(const PhaseRunner&) = delete;
  PhaseRunner& operator=(const PhaseRunner&) = delete;

  Phase phase() const { return phase_; }
  // s simulated when the phase began (or its clock last restarted)
  double start() const { return start_; }
  const Log& log() const { return *log_; }

  // phase `p` begins at `now`. False when `p` is the phase under way: planned
  // again after a wait it is still the same phase, and is not logged again
  bool begin(Phase p, double now) {
    const bool again = phase_ == p;
    phase_ = p;
    start_ = now;
    if (!again) log_->emplace_back(p, now);
    return !again;
  }
  // the phase's clock starts again (a second try within the phase, e.g. the cup pressed lower)
  void restart(double now) { start_ = now; }
  // the machine stops in `p` (done): neither logged nor timed
  void end(Phase p) { phase_ = p; }

  // the phase's plan waits for the other arm to come to rest (the wait
  // outlives a change of phase: only wait_over ends it)
  void wait() { waiting_ = true; }
  bool waiting() const { return waiting_; }
  // the wait ends once the other arm rests: true when the phase is to be planned again
  bool wait_over(bool other_at_rest) {
    if (!other_at_rest) return false;
    waiting_ = false;
    return true;
  }

 private:
  Phase phase_;
  double start_ = 0.0;
  bool waiting_ = false;
  Log own_log_;
  Log* log_;
};

}  // namespace jenga::game
