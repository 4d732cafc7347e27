// Sessions: every game is recorded as JSON Lines so that `jenga replay` can
// re-run it headless and check it bit for bit.
//
//   line 1   {"type":"header","format":2,"build":...,"seed":...,"ode_seed":...,
//             "tower":{...},"scene":{...},"mode":...,"hash_every":N,
//             "motion":{"rate":30,"chunk_frames":30}}
//   then     {"type":"command","step":S,"command":{...}}   a command took effect at step S
//            {"type":"hash","step":S,"hash":"0123456789abcdef"}
//            {"type":"turn","step":S,"result":{...}}        a turn ended
//            {"type":"motion","step":S,"from":F,"to":T,"frames":N,"data":...}
//                                       the picture's motion, steps F..T <= S (game/motion.h)
//            {"type":"end","step":S}                         the recording closed cleanly
// Steps never decrease. A file without the end line, or with a cut last
// line, is "truncated" (cut: a crash or a kill); a header of another format
// version is refused. Format 1 (no motion) is still read: such a session is
// drawn by re-simulating it.
#pragma once

#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "game/motion.h"

namespace jenga::game {

constexpr int kSessionFormat = 2;
constexpr int kOldestSessionFormat = 1;

// a session file that cannot be used; `kind` is machine-readable
class SessionError : public std::runtime_error {
 public:
  enum class Kind { kMissing, kCorrupt, kTruncated, kVersion, kIo };
  SessionError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }
  const char* kind_name() const;

 private:
  Kind kind_;
};

struct SessionHeader {
  int format = kSessionFormat;
  std::string build;       // build identity of the recording binary
  uint64_t seed = 0;       // the game's seed (tower tolerances, planners, autoplay)
  uint64_t ode_seed = 0;   // ODE's process random seed at session start
  std::string mode;        // "one-player", "two-player", "autoplay", "build"
  int hash_every = 500;    // steps between state hashes
  nlohmann::json tower;    // the TowerDef
  nlohmann::json scene;    // the scene definition used (its JSON)
  nlohmann::json extra;    // anything else the game records
  std::optional<MotionFormat> motion;  // format 2: the motion is recorded at this rate
};

enum class EntryType { kCommand, kHash, kTurn, kEnd };

struct SessionEntry {
  EntryType type = EntryType::kCommand;
  uint64_t step = 0;
  nlohmann::json body;  // command / turn result; for a hash, the string
  uint64_t hash = 0;
};

struct Session {
  SessionHeader header;
  std::vector<SessionEntry> entries;
  bool complete = false;  // has the end line
  std::vector<MotionChunk> motion;  // the recorded motion, in step order (format 2)
  // the last step the file records (any entry or motion frame)
  uint64_t last_step() const;
  bool has_motion() const { return !motion.empty(); }
};

// the identity of this build (git commit and compiler), as recorded
std::string build_identity();

// formats and parses a 64-bit hash as 16 lowercase hex digits
std::string hash_to_hex(uint64_t h);
std::optional<uint64_t> hash_from_hex(const std::string& s);

// appends to a session file as the game runs; each line is flushed so that a
// crash leaves a readable (truncated) file
class SessionWriter {
 public:
  // throws SessionError(kIo) if the file cannot be created
  SessionWriter(const std::string& path, const SessionHeader& header);
  ~SessionWriter();
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  void command(uint64_t step, const nlohmann::json& command);
  void hash(uint64_t step, uint64_t hash);
  void turn(uint64_t step, const nlohmann::json& result);
  // a chunk of the motion, written when its last frame is taken (or at the
  // close, for the last one)
  void motion(const MotionChunk& chunk);
  // writes the end line and closes the file
  void close(uint64_t step);
  const std::string& path() const { return path_; }

 private:
  void line(const nlohmann::json& j, uint64_t step);
  std::string path_;
  std::ofstream out_;
  uint64_t last_step_ = 0;
  bool closed_ = false;
};

// reads a whole session; throws SessionError naming the line and what is wrong.
// With allow_truncated, a file that lacks its end line (or whose last line is
// cut) is returned with complete = false instead of throwing kTruncated.
Session read_session(const std::string& path, bool allow_truncated = false);
Session parse_session(const std::string& text, const std::string& source, bool allow_truncated = false);

nlohmann::json header_to_json(const SessionHeader& h);

}  // namespace jenga::game
