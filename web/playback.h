// Watching a recorded game (issue 19): a viewer's picture stream shows a
// session's recorded motion instead of the live game, with its own clock
// (play, pause, seek, speed 0.25-8x), through the same stream, the same
// renderer and the viewer's own camera. No physics runs: the frames are the
// recording's (game/motion.h), interpolated between recorded frames.
//
// A Playback is made on an HTTP thread from a session file (it reads and
// checks the whole file once), its clock is set by HTTP threads, and the
// room's render thread samples it; one mutex guards both.
#pragma once

#include <chrono>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "game/motion.h"
#include "game/session.h"

namespace jenga::web {

// a refusal, as the REST answer gives it
class PlaybackError : public std::runtime_error {
 public:
  PlaybackError(int status, std::string code, const std::string& message)
      : std::runtime_error(message), status_(status), code_(std::move(code)) {}
  int status() const { return status_; }
  const std::string& code() const { return code_; }

 private:
  int status_;
  std::string code_;
};

inline constexpr double kMinPlaybackSpeed = 0.25, kMaxPlaybackSpeed = 8.0;

class Playback {
 public:
  using Clock = std::chrono::steady_clock;
  // the session `id` of `sessions_dir`; throws PlaybackError (404 unknown,
  // 422 unreadable or without recorded motion, naming what is wrong)
  static std::shared_ptr<Playback> open(const std::string& sessions_dir, const std::string& id, double dt,
                                        Clock::time_point now);

  const std::string& session() const { return id_; }
  double duration() const { return duration_; }  // s of simulated time
  // PlaybackError 422 (out_of_range) for a time outside the recording or a
  // speed outside 0.25..8: what seek and set_speed check first
  void check_seek(double t) const;
  static void check_speed(double speed);
  // the clock
  void seek(double t, Clock::time_point now);
  void set_speed(double speed, Clock::time_point now);
  void set_playing(bool playing, Clock::time_point now);
  // where the clock is: s from the recording's start, within [0, duration]
  double position(Clock::time_point now) const;
  // the recorded frame at `t` s (interpolated); render thread
  game::MotionFrame frame_at(double t) const;
  // {session, t, duration, speed, playing, ended, cut, recorded_by, format, turns: [{t, block, outcome}]}
  nlohmann::json status(Clock::time_point now) const;

 private:
  Playback(std::string id, game::Session session, double dt);
  double position_locked(Clock::time_point now) const;

  const std::string id_;
  const double dt_;
  game::SessionHeader header_;
  bool complete_ = false;
  nlohmann::json turns_ = nlohmann::json::array();
  double start_s_ = 0, duration_ = 0;  // the first recorded frame's time; the last's, from it
  mutable std::mutex mutex_;
  game::MotionTrack track_;  // its decoded-chunk cache changes on every sample: under mutex_
  double anchor_t_ = 0;      // position at anchor_wall_
  Clock::time_point anchor_wall_;
  double speed_ = 1.0;
  bool playing_ = true;
};

}  // namespace jenga::web
