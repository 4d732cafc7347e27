// Exporting a recorded session as video (issues #8, #19): a session that
// carries its motion (format 2) is drawn from the recorded motion, with no
// physics, whichever build recorded it; a format-1 session (or one exported
// with source = kReplay) is replayed headless, its state hashes checked as
// `jenga replay` does. Every output frame is rendered with the full renderer
// and the frames go to an H.264 MP4 (engine/video) or to PNG files.
//
// Frame k shows the simulated state at t_k = from + k / fps, that is after
// step n_k = max(1, round(t_k / dt)); an export of [from, to) has
// floor((to - from) * fps) frames and lasts that many frames / fps.
//
// Files appear under their final names only when complete: the MP4 is written
// as OUT.part beside OUT and renamed at the end; PNG frames are each written
// under a .part name and renamed, and on failure the frames already written
// are removed again. Used by `jenga export` and by the server's export jobs.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

#include "engine/render/camera.h"
#include "engine/render/renderer.h"
#include "engine/render/scene_builder.h"
#include "game/replay.h"

namespace jenga::web {

// where the frames come from
enum class ExportSource {
  kAuto,    // the recorded motion when the session has it, else the replay
  kMotion,  // the recorded motion (a format-1 session is refused)
  kReplay,  // re-simulate the session with this build (hashes checked)
};
const char* to_string(ExportSource s);

struct ExportOptions {
  ExportSource source = ExportSource::kAuto;
  int width = 1280;  // pixels (even for MP4)
  int height = 720;
  int fps = 30;
  OrbitView view;                // the camera; the stream's default view
  double from_s = 0.0;           // s of simulated time
  std::optional<double> to_s;    // s; the session's end when empty
  std::string frames_dir;        // non-empty: PNG frames here instead of an MP4
  RenderOptions render;          // the stream's settings (fast, post-AA)
  int crf = 23;                  // x264 quality
  bool threaded_encoder = true;  // encode on another thread while rendering (MP4 renders on its own thread too)
  // MP4: render threads, each with its own renderer, taking the frames in
  // turn (two: one anti-aliases and converts while the other rasterises)
  int render_workers = 2;
};

// what went wrong, machine-readable: bad options or paths (a user's error),
// the replay disagreeing with the recording, the encoder or renderer failing
class ExportError : public std::runtime_error {
 public:
  enum class Kind { kBadInput, kMismatch, kEncoder, kCancelled };
  ExportError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

// the frames an export will produce, checked against the session
struct ExportPlan {
  ExportSource source = ExportSource::kReplay;  // resolved: kMotion or kReplay
  double dt = 0.002;      // s a step
  uint64_t end_step = 0;  // the session's last step
  double session_s = 0;   // end_step * dt
  double from_s = 0, to_s = 0;
  int fps = 30;
  int64_t frames = 0;
  uint64_t step_of(int64_t frame) const;  // n_k
};

// throws ExportError(kBadInput) naming the option (size, fps, camera, from,
// to) when it is impossible for this session
ExportPlan plan_export(const game::Session& session, const SceneDef& scene,
                       const ExportOptions& options);

struct ExportProgress {
  // frames replayed and handed to the renderer (an MP4's render thread is at
  // most a couple of frames behind; the file is complete when the call returns)
  int64_t frames_done = 0;
  int64_t frames_total = 0;
  uint64_t steps_done = 0;
  uint64_t steps_total = 0;
};

struct ExportResult {
  ExportPlan plan;
  game::ReplayReport replay;
  std::string out;  // the MP4 or the frames directory
  int64_t frames = 0;
  std::string encoder;  // "libx264", or "png"
  bool cut = false;     // the session has no end line (the recording was cut): drawn up to its last frame
};

// `progress` is called after every frame; returning false cancels the export
// (ExportError kCancelled, nothing left behind). Throws ExportError; an
// unwritable output path is kBadInput, a hash mismatch kMismatch.
ExportResult export_session(const game::Session& session, const ArmModel& model,
                            const SceneDef& scene, const std::string& out_path,
                            const ExportOptions& options,
                            const std::function<bool(const ExportProgress&)>& progress = {});

// what the renderer draws for the replayed game: the simulated link bodies
// where physics has them, the block in play highlighted (as the live stream)
SceneInput export_scene_input(const game::Game& game, const SceneDef& scene, const ArmModel& model,
                              const Camera& camera);

// checks every chunk of a session's recorded motion; throws
// ExportError(kBadInput) naming the chunk's line and what is wrong
void check_motion(const game::Session& session);

}  // namespace jenga::web
