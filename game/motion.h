// The recorded motion of a session (format 2, issue 19): what the picture
// showed, at a fixed rate, so that a session can be drawn again without the
// physics that made it (by another build, or faster than re-simulating).
//
// A frame holds every block's pose and size, both arms' measured joints, the
// highlighted blocks and the held block of each arm. Frames are taken after
// the steps n_k = max(1, round(k / (rate dt))), k = 0, 1, ... (the export's
// frame steps at the same rate, so a 30 fps export from 0 s draws recorded
// frames exactly), and written in chunks of `chunk_frames` frames, one
// session line each:
//
//   {"type":"motion","step":S,"from":FIRST,"to":LAST,"frames":N,"data":"<base64>"}
//
// `data` is zlib's deflate of the chunk's frames, quantized (positions and
// sizes to 10 um, joints to 10 urad, quaternions to 1/32767) and written as
// varint differences to the frame before, listing only the blocks and arms
// whose quantized values changed. A chunk's first frame lists everything, so
// each chunk decodes on its own: a seek decodes one chunk, and a file cut by
// a crash loses at most the chunk being filled.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/physics/world_types.h"

namespace jenga::game {

struct MotionBlock {
  uint32_t id = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();                // centre (m)
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();     // x = long axis
  Eigen::Vector3d size = Eigen::Vector3d::Zero();               // length, width, height (m)
};

struct MotionFrame {
  uint64_t step = 0;
  std::vector<MotionBlock> blocks;  // by id, ascending
  std::array<JointVector, kNumArms> q{JointVector::Zero(), JointVector::Zero()};  // rad, measured
  std::vector<uint32_t> highlighted;  // in play, then queued next
  std::array<std::optional<uint32_t>, kNumArms> held;
};

// a chunk as the session file holds it (still compressed)
struct MotionChunk {
  uint64_t from_step = 0;  // its first frame's step
  uint64_t to_step = 0;    // its last frame's step
  int frames = 0;
  std::string data;  // base64 of the deflated frames
  size_t line = 0;   // where it was read (0: not read from a file)
};

// a chunk that does not decode: names what is wrong with it
class MotionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MotionFormat {
  int rate = 30;          // frames per simulated second
  int chunk_frames = 30;  // frames per session line
};

// the step of recorded frame k at `rate` frames a second with step `dt`
uint64_t motion_frame_step(int64_t k, int rate, double dt);

// one frame of the world as the picture shows it
MotionFrame motion_frame(const WorldSnapshot& snap, const std::vector<uint32_t>& highlighted);

// Builds the chunks while a game runs: add() every frame in order; a full
// chunk comes back to be written. Deterministic: the same frames give the
// same bytes.
class MotionEncoder {
 public:
  explicit MotionEncoder(MotionFormat format = {}) : format_(format) {}
  // the next frame; returns the chunk once it holds chunk_frames frames
  std::optional<MotionChunk> add(const MotionFrame& frame);
  // the frames not yet written, as a last (shorter) chunk
  std::optional<MotionChunk> flush();
  const MotionFormat& format() const { return format_; }

 private:
  MotionFormat format_;
  std::vector<MotionFrame> pending_;
};

// the frames of one chunk; throws MotionError naming what is wrong (bad
// base64, a deflate stream cut or corrupted, a count or step that disagrees)
std::vector<MotionFrame> decode_motion_chunk(const MotionChunk& chunk);

// Random access into a session's motion: the state at any step, between two
// recorded frames interpolated (positions and joints linearly, orientations
// by slerp; the highlighted and held blocks of the earlier frame). Decodes a
// chunk when first needed and keeps the last two.
class MotionTrack {
 public:
  // the chunks in step order (a session's); throws MotionError when they
  // overlap or are out of order
  explicit MotionTrack(std::vector<MotionChunk> chunks);
  bool empty() const { return chunks_.empty(); }
  uint64_t first_step() const;
  uint64_t last_step() const;
  size_t chunks() const { return chunks_.size(); }
  // the state at `step` (fractional), clamped to the recorded range
  MotionFrame sample(double step) const;

 private:
  const std::vector<MotionFrame>& decoded(size_t chunk) const;
  std::vector<MotionChunk> chunks_;
  mutable std::map<size_t, std::vector<MotionFrame>> cache_;
  mutable std::vector<size_t> cache_order_;
};

// base64 (RFC 4648, with padding); decode returns nullopt for bad input
std::string base64_encode(const std::string& bytes);
std::optional<std::string> base64_decode(const std::string& text);

}  // namespace jenga::game
