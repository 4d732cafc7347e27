#include "web/playback.h"

#include <algorithm>
#include <cmath>

#include "web/api.h"

namespace jenga::web {

namespace {
std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", s);
  return buf;
}
}  // namespace

std::shared_ptr<Playback> Playback::open(const std::string& sessions_dir, const std::string& id, double dt,
                                         Clock::time_point now) {
  const auto path = session_path(sessions_dir, id);
  if (!path) throw PlaybackError(404, "unknown_session", "no session '" + id + "'");
  game::Session s;
  try {
    // a live or cut session plays up to its last recorded frame
    s = game::read_session(*path, /*allow_truncated=*/true);
  } catch (const game::SessionError& e) {
    throw PlaybackError(422, "bad_session", std::string(e.kind_name()) + ": " + e.what());
  }
  if (!s.has_motion())
    throw PlaybackError(422, "no_motion",
                        "session '" + id + "' (format " + std::to_string(s.header.format) + ", recorded by " +
                            s.header.build +
                            ") holds no recorded motion, so it cannot be watched; export it as a video instead");
  try {
    for (const game::MotionChunk& c : s.motion) (void)game::decode_motion_chunk(c);
  } catch (const game::MotionError& e) {
    throw PlaybackError(422, "bad_session", "corrupt: " + id + ": " + e.what());
  }
  std::shared_ptr<Playback> p(new Playback(id, std::move(s), dt));
  p->anchor_wall_ = now;
  return p;
}

Playback::Playback(std::string id, game::Session session, double dt)
    : id_(std::move(id)), dt_(dt), header_(session.header), complete_(session.complete),
      track_(session.motion) {
  start_s_ = static_cast<double>(track_.first_step()) * dt_;
  duration_ = static_cast<double>(track_.last_step()) * dt_ - start_s_;
  for (const game::SessionEntry& e : session.entries) {
    if (e.type != game::EntryType::kTurn || !e.body.is_object() || !e.body.contains("block")) continue;
    const double t = std::clamp(static_cast<double>(e.step) * dt_ - start_s_, 0.0, duration_);
    turns_.push_back({{"t", t}, {"block", e.body["block"]}, {"outcome", e.body.value("outcome", "")}});
  }
}

double Playback::position_locked(Clock::time_point now) const {
  double t = anchor_t_;
  if (playing_) t += std::chrono::duration<double>(now - anchor_wall_).count() * speed_;
  return std::clamp(t, 0.0, duration_);
}

double Playback::position(Clock::time_point now) const {
  std::lock_guard lock(mutex_);
  return position_locked(now);
}

void Playback::check_seek(double t) const {
  if (!std::isfinite(t) || t < 0 || t > duration_ + 1e-9)
    throw PlaybackError(422, "out_of_range",
                        "t: " + seconds(t) + " s is outside the recording (0 to " + seconds(duration_) + " s)");
}

void Playback::check_speed(double speed) {
  if (!std::isfinite(speed) || speed < kMinPlaybackSpeed || speed > kMaxPlaybackSpeed)
    throw PlaybackError(422, "out_of_range", "speed: " + seconds(speed) + " is outside 0.25..8");
}

void Playback::seek(double t, Clock::time_point now) {
  check_seek(t);
  std::lock_guard lock(mutex_);
  anchor_t_ = std::min(t, duration_);
  anchor_wall_ = now;
}

void Playback::set_speed(double speed, Clock::time_point now) {
  check_speed(speed);
  std::lock_guard lock(mutex_);
  anchor_t_ = position_locked(now);
  anchor_wall_ = now;
  speed_ = speed;
}

void Playback::set_playing(bool playing, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  anchor_t_ = position_locked(now);
  // play at the end starts again from the beginning
  if (playing && !playing_ && anchor_t_ >= duration_) anchor_t_ = 0;
  anchor_wall_ = now;
  playing_ = playing;
}

game::MotionFrame Playback::frame_at(double t) const {
  std::lock_guard lock(mutex_);
  return track_.sample((start_s_ + t) / dt_);
}

nlohmann::json Playback::status(Clock::time_point now) const {
  std::lock_guard lock(mutex_);
  const double t = position_locked(now);
  return {{"session", id_},
          {"t", t},
          {"duration", duration_},
          {"speed", speed_},
          {"playing", playing_ && t < duration_},
          {"ended", t >= duration_},
          {"cut", !complete_},
          {"recorded_by", header_.build},
          {"format", header_.format},
          {"mode", header_.mode},
          {"turns", turns_}};
}

}  // namespace jenga::web
