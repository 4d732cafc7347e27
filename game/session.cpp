#include "game/session.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

#ifndef JENGA_BUILD_ID
#define JENGA_BUILD_ID "unknown"
#endif

namespace jenga::game {

namespace {

using nlohmann::json;

[[noreturn]] void corrupt(const std::string& source, size_t line, const std::string& what) {
  throw SessionError(SessionError::Kind::kCorrupt,
                     source + ": line " + std::to_string(line) + ": " + what);
}

uint64_t read_step(const json& j, const std::string& source, size_t line) {
  auto it = j.find("step");
  if (it == j.end() || !it->is_number_unsigned()) corrupt(source, line, "step: expected a non-negative integer");
  return it->get<uint64_t>();
}

SessionHeader read_header(const json& j, const std::string& source) {
  if (!j.is_object() || j.value("type", "") != "header") corrupt(source, 1, "the first line must be the header");
  SessionHeader h;
  auto format = j.find("format");
  if (format == j.end() || !format->is_number_integer()) corrupt(source, 1, "format: expected an integer");
  h.format = format->get<int>();
  if (h.format < kOldestSessionFormat || h.format > kSessionFormat)
    throw SessionError(SessionError::Kind::kVersion,
                       source + ": session format version " + std::to_string(h.format) +
                           " is not supported (this build reads versions " + std::to_string(kOldestSessionFormat) +
                           " to " + std::to_string(kSessionFormat) + ")" +
                           (j.contains("build") && j["build"].is_string()
                                ? "; it was recorded by " + j["build"].get<std::string>()
                                : std::string()));
  try {
    h.build = j.at("build").get<std::string>();
    h.seed = j.at("seed").get<uint64_t>();
    h.ode_seed = j.at("ode_seed").get<uint64_t>();
    h.mode = j.at("mode").get<std::string>();
    h.hash_every = j.at("hash_every").get<int>();
    h.tower = j.at("tower");
    h.scene = j.at("scene");
    h.extra = j.value("extra", json::object());
    if (h.format >= 2 && j.contains("motion")) {
      MotionFormat m;
      m.rate = j.at("motion").at("rate").get<int>();
      m.chunk_frames = j.at("motion").at("chunk_frames").get<int>();
      if (m.rate < 1 || m.rate > 1000 || m.chunk_frames < 1) corrupt(source, 1, "motion: rate or chunk_frames out of range");
      h.motion = m;
    }
  } catch (const json::exception& e) {
    corrupt(source, 1, std::string("header: ") + e.what());
  }
  if (h.hash_every <= 0) corrupt(source, 1, "hash_every: must be positive");
  return h;
}

}  // namespace

const char* SessionError::kind_name() const {
  switch (kind_) {
    case Kind::kMissing: return "missing";
    case Kind::kCorrupt: return "corrupt";
    case Kind::kTruncated: return "truncated";
    case Kind::kVersion: return "version";
    case Kind::kIo: return "io";
  }
  return "unknown";
}

std::string build_identity() { return std::string(JENGA_BUILD_ID) + " gcc " + __VERSION__; }

std::string hash_to_hex(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::optional<uint64_t> hash_from_hex(const std::string& s) {
  if (s.size() != 16) return std::nullopt;
  uint64_t h = 0;
  for (char c : s) {
    int v;
    if (c >= '0' && c <= '9') v = c - '0';
    else if (c >= 'a' && c <= 'f') v = c - 'a' + 10;
    else return std::nullopt;
    h = (h << 4) | static_cast<uint64_t>(v);
  }
  return h;
}

json header_to_json(const SessionHeader& h) {
  json j = {{"type", "header"}, {"format", h.format},     {"build", h.build},
          {"seed", h.seed},   {"ode_seed", h.ode_seed}, {"mode", h.mode},
          {"hash_every", h.hash_every}, {"tower", h.tower}, {"scene", h.scene},
          {"extra", h.extra.is_null() ? json::object() : h.extra}};
  if (h.motion) j["motion"] = {{"rate", h.motion->rate}, {"chunk_frames", h.motion->chunk_frames}};
  return j;
}

uint64_t Session::last_step() const {
  uint64_t s = 0;
  for (const SessionEntry& e : entries) s = std::max(s, e.step);
  if (!motion.empty()) s = std::max(s, motion.back().to_step);
  return s;
}

SessionWriter::SessionWriter(const std::string& path, const SessionHeader& header)
    : path_(path), out_(path, std::ios::out | std::ios::trunc) {
  if (!out_)
    throw SessionError(SessionError::Kind::kIo,
                       path + ": cannot create the session file (" + std::strerror(errno) + ")");
  out_ << header_to_json(header).dump() << '\n';
  out_.flush();
  if (!out_) throw SessionError(SessionError::Kind::kIo, path + ": cannot write the session file (disk full?)");
}

SessionWriter::~SessionWriter() {
  // a writer destroyed without close() leaves a truncated session on purpose:
  // the game did not end cleanly
}

void SessionWriter::line(const json& j, uint64_t step) {
  if (closed_) throw std::logic_error("session " + path_ + " is closed");
  if (step < last_step_) throw std::logic_error("session steps must not decrease");
  last_step_ = step;
  out_ << j.dump() << '\n';
  out_.flush();
  if (!out_) {
    closed_ = true;  // a stream that failed once writes nothing sensible again
    throw SessionError(SessionError::Kind::kIo, path_ + ": write failed (disk full?)");
  }
}

void SessionWriter::command(uint64_t step, const json& command) {
  line({{"type", "command"}, {"step", step}, {"command", command}}, step);
}
void SessionWriter::hash(uint64_t step, uint64_t h) {
  line({{"type", "hash"}, {"step", step}, {"hash", hash_to_hex(h)}}, step);
}
void SessionWriter::turn(uint64_t step, const json& result) {
  line({{"type", "turn"}, {"step", step}, {"result", result}}, step);
}
void SessionWriter::motion(const MotionChunk& c) {
  // written when its last frame is taken, or at the close (a later step,
  // after lines of steps past its last frame)
  const uint64_t step = std::max(c.to_step, last_step_);
  line({{"type", "motion"},
        {"step", step},
        {"from", c.from_step},
        {"to", c.to_step},
        {"frames", c.frames},
        {"data", c.data}},
       step);
}
void SessionWriter::close(uint64_t step) {
  line({{"type", "end"}, {"step", step}}, step);
  closed_ = true;
  out_.close();
}

Session parse_session(const std::string& text, const std::string& source, bool allow_truncated) {
  Session s;
  if (text.empty()) throw SessionError(SessionError::Kind::kCorrupt, source + ": empty file");
  std::istringstream in(text);
  std::string line;
  size_t n = 0;
  uint64_t last_step = 0;
  const bool ends_with_newline = text.back() == '\n';
  while (std::getline(in, line)) {
    ++n;
    const bool last_line = in.peek() == EOF;
    json j;
    try {
      j = json::parse(line);
    } catch (const json::parse_error&) {
      if (last_line && !ends_with_newline && n > 1) {
        // a line cut in the middle: the recording stopped while writing
        if (allow_truncated) return s;
        throw SessionError(SessionError::Kind::kTruncated,
                           source + ": truncated: line " + std::to_string(n) + " is cut off");
      }
      corrupt(source, n, "not valid JSON");
    }
    if (n == 1) {
      s.header = read_header(j, source);
      continue;
    }
    if (s.complete) corrupt(source, n, "entry after the end line");
    if (!j.is_object() || !j.contains("type") || !j["type"].is_string()) corrupt(source, n, "type: missing");
    SessionEntry e;
    e.step = read_step(j, source, n);
    if (e.step < last_step) corrupt(source, n, "step goes backwards");
    last_step = e.step;
    const std::string type = j["type"];
    if (type == "command") {
      e.type = EntryType::kCommand;
      if (!j.contains("command") || !j["command"].is_object()) corrupt(source, n, "command: expected an object");
      e.body = j["command"];
    } else if (type == "hash") {
      e.type = EntryType::kHash;
      const auto h = j.contains("hash") && j["hash"].is_string() ? hash_from_hex(j["hash"]) : std::nullopt;
      if (!h) corrupt(source, n, "hash: expected 16 hex digits");
      e.hash = *h;
    } else if (type == "turn") {
      e.type = EntryType::kTurn;
      if (!j.contains("result")) corrupt(source, n, "result: missing");
      e.body = j["result"];
    } else if (type == "motion") {
      if (s.header.format < 2) corrupt(source, n, "motion in a format 1 session");
      MotionChunk c;
      c.line = n;
      try {
        c.from_step = j.at("from").get<uint64_t>();
        // (the first format-2 files wrote the last frame's step as the line's)
        c.to_step = j.contains("to") ? j.at("to").get<uint64_t>() : e.step;
        c.frames = j.at("frames").get<int>();
        c.data = j.at("data").get<std::string>();
      } catch (const json::exception&) {
        corrupt(source, n, "motion: expected from, to, frames and data");
      }
      if (c.frames < 1 || c.from_step > c.to_step || c.to_step > e.step)
        corrupt(source, n, "motion: from, to and step out of order");
      if (!s.motion.empty() && c.from_step <= s.motion.back().to_step)
        corrupt(source, n, "motion: overlaps the chunk before");
      s.motion.push_back(std::move(c));
      continue;
    } else if (type == "end") {
      e.type = EntryType::kEnd;
      s.complete = true;
    } else {
      corrupt(source, n, "unknown entry type '" + type + "'");
    }
    s.entries.push_back(std::move(e));
  }
  if (!s.complete && !allow_truncated)
    throw SessionError(SessionError::Kind::kTruncated,
                       source + ": truncated: no end line after line " + std::to_string(n));
  return s;
}

Session read_session(const std::string& path, bool allow_truncated) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SessionError(SessionError::Kind::kMissing, path + ": no such session file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_session(ss.str(), path, allow_truncated);
}

}  // namespace jenga::game
