#include "game/motion.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>

namespace jenga::game {

namespace {

constexpr double kPosUnit = 1e-5;    // m
constexpr double kAngleUnit = 1e-5;  // rad
constexpr double kQuatUnit = 32767.0;
constexpr size_t kMaxChunkBytes = 64u << 20;  // what one chunk may inflate to

// a frame in integers: what the encoder compares and the decoder rebuilds
struct QBlock {
  std::array<int64_t, 7> pose{};  // x y z (kPosUnit), qw qx qy qz (1/kQuatUnit)
  std::array<int64_t, 3> size{};
  bool operator==(const QBlock&) const = default;
};
struct QFrame {
  uint64_t step = 0;
  std::map<uint32_t, QBlock> blocks;
  std::array<std::array<int64_t, kNumJoints>, kNumArms> q{};
  std::vector<uint32_t> highlighted;
  std::array<int64_t, kNumArms> held{};  // block id + 1, 0: none
};

int64_t quantize(double x, double unit) { return std::llround(x / unit); }

QFrame quantize(const MotionFrame& f) {
  QFrame q;
  q.step = f.step;
  for (const MotionBlock& b : f.blocks) {
    QBlock qb;
    Eigen::Quaterniond r = b.q_WB.normalized();
    if (r.w() < 0) r.coeffs() = -r.coeffs();  // one of the two signs
    for (int i = 0; i < 3; ++i) qb.pose[i] = quantize(b.p_W[i], kPosUnit);
    qb.pose[3] = std::lround(r.w() * kQuatUnit);
    qb.pose[4] = std::lround(r.x() * kQuatUnit);
    qb.pose[5] = std::lround(r.y() * kQuatUnit);
    qb.pose[6] = std::lround(r.z() * kQuatUnit);
    for (int i = 0; i < 3; ++i) qb.size[i] = quantize(b.size[i], kPosUnit);
    q.blocks[b.id] = qb;
  }
  for (int a = 0; a < kNumArms; ++a)
    for (int j = 0; j < kNumJoints; ++j) q.q[a][j] = quantize(f.q[a][j], kAngleUnit);
  q.highlighted = f.highlighted;
  for (int a = 0; a < kNumArms; ++a) q.held[a] = f.held[a] ? int64_t{*f.held[a]} + 1 : 0;
  return q;
}

MotionFrame dequantize(const QFrame& q) {
  MotionFrame f;
  f.step = q.step;
  f.blocks.reserve(q.blocks.size());
  for (const auto& [id, qb] : q.blocks) {
    MotionBlock b;
    b.id = id;
    for (int i = 0; i < 3; ++i) b.p_W[i] = static_cast<double>(qb.pose[i]) * kPosUnit;
    b.q_WB = Eigen::Quaterniond(qb.pose[3] / kQuatUnit, qb.pose[4] / kQuatUnit, qb.pose[5] / kQuatUnit,
                                qb.pose[6] / kQuatUnit);
    if (b.q_WB.norm() < 0.5) throw MotionError("block " + std::to_string(id) + ": orientation is not a rotation");
    b.q_WB.normalize();
    for (int i = 0; i < 3; ++i) b.size[i] = static_cast<double>(qb.size[i]) * kPosUnit;
    f.blocks.push_back(b);
  }
  for (int a = 0; a < kNumArms; ++a)
    for (int j = 0; j < kNumJoints; ++j) f.q[a][j] = static_cast<double>(q.q[a][j]) * kAngleUnit;
  f.highlighted = q.highlighted;
  for (int a = 0; a < kNumArms; ++a)
    if (q.held[a] > 0) f.held[a] = static_cast<uint32_t>(q.held[a] - 1);
  return f;
}

// --- bytes ---

void put_varint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}
void put_signed(std::string& out, int64_t v) {
  put_varint(out, (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63));  // zigzag
}

class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  uint64_t varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (pos_ >= bytes_.size()) throw MotionError("the frames end in the middle of a number");
      const auto c = static_cast<uint8_t>(bytes_[pos_++]);
      v |= static_cast<uint64_t>(c & 0x7f) << shift;
      if (!(c & 0x80)) return v;
    }
    throw MotionError("a number is longer than 64 bits");
  }
  int64_t signed_varint() {
    const uint64_t z = varint();
    return static_cast<int64_t>(z >> 1) ^ -static_cast<int64_t>(z & 1);
  }
  uint8_t byte() {
    if (pos_ >= bytes_.size()) throw MotionError("the frames end in the middle of a frame");
    return static_cast<uint8_t>(bytes_[pos_++]);
  }
  bool done() const { return pos_ == bytes_.size(); }

 private:
  const std::string& bytes_;
  size_t pos_ = 0;
};

constexpr uint8_t kNewBlock = 1;
constexpr uint8_t kHighlightChanged = 1, kHeldChanged = 2;

// one frame as differences to `prev` (nullptr: the chunk's first frame)
void encode_frame(std::string& out, const QFrame& f, const QFrame* prev, uint64_t prev_step) {
  put_varint(out, f.step - prev_step);
  std::vector<std::pair<uint32_t, const QBlock*>> changed;
  for (const auto& [id, b] : f.blocks) {
    const QBlock* before = nullptr;
    if (prev) {
      auto it = prev->blocks.find(id);
      if (it != prev->blocks.end()) before = &it->second;
    }
    if (!before || !(*before == b)) changed.emplace_back(id, &b);
  }
  put_varint(out, changed.size());
  for (const auto& [id, b] : changed) {
    const QBlock* before = nullptr;
    if (prev) {
      auto it = prev->blocks.find(id);
      if (it != prev->blocks.end()) before = &it->second;
    }
    put_varint(out, id);
    const bool is_new = before == nullptr || before->size != b->size;
    out.push_back(static_cast<char>(is_new ? kNewBlock : 0));
    for (int i = 0; i < 7; ++i) put_signed(out, b->pose[i] - (before ? before->pose[i] : 0));
    if (is_new)
      for (int i = 0; i < 3; ++i) put_signed(out, b->size[i]);
  }
  uint8_t mask = 0;
  for (int a = 0; a < kNumArms; ++a)
    if (!prev || prev->q[a] != f.q[a]) mask |= static_cast<uint8_t>(1u << a);
  out.push_back(static_cast<char>(mask));
  for (int a = 0; a < kNumArms; ++a)
    if (mask & (1u << a))
      for (int j = 0; j < kNumJoints; ++j) put_signed(out, f.q[a][j] - (prev ? prev->q[a][j] : 0));
  uint8_t flags = 0;
  if (!prev || prev->highlighted != f.highlighted) flags |= kHighlightChanged;
  if (!prev || prev->held != f.held) flags |= kHeldChanged;
  out.push_back(static_cast<char>(flags));
  if (flags & kHighlightChanged) {
    put_varint(out, f.highlighted.size());
    for (uint32_t id : f.highlighted) put_varint(out, id);
  }
  if (flags & kHeldChanged)
    for (int a = 0; a < kNumArms; ++a) put_varint(out, static_cast<uint64_t>(f.held[a]));
}

void decode_frame(Reader& in, QFrame& state, bool first, uint64_t prev_step) {
  const uint64_t dstep = in.varint();
  if (!first && dstep == 0) throw MotionError("two frames at the same step");
  state.step = prev_step + dstep;
  if (first) state = QFrame{state.step, {}, {}, {}, {}};
  const uint64_t n = in.varint();
  if (n > 1'000'000) throw MotionError("a frame lists " + std::to_string(n) + " blocks");
  for (uint64_t i = 0; i < n; ++i) {
    const uint64_t id = in.varint();
    if (id > 0xffffffffu) throw MotionError("a block id is out of range");
    const uint8_t flags = in.byte();
    auto it = state.blocks.find(static_cast<uint32_t>(id));
    const bool is_new = flags & kNewBlock;
    if (!is_new && it == state.blocks.end())
      throw MotionError("block " + std::to_string(id) + " moves before the chunk has given it");
    QBlock b = is_new || it == state.blocks.end() ? QBlock{} : it->second;
    QBlock base = is_new ? QBlock{} : b;
    for (int k = 0; k < 7; ++k) b.pose[k] = base.pose[k] + in.signed_varint();
    if (is_new)
      for (int k = 0; k < 3; ++k) {
        b.size[k] = in.signed_varint();
        if (b.size[k] <= 0) throw MotionError("block " + std::to_string(id) + ": size is not positive");
      }
    state.blocks[static_cast<uint32_t>(id)] = b;
  }
  const uint8_t mask = in.byte();
  if (first && mask != (1u << kNumArms) - 1) throw MotionError("the chunk's first frame lacks an arm");
  for (int a = 0; a < kNumArms; ++a)
    if (mask & (1u << a))
      for (int j = 0; j < kNumJoints; ++j) state.q[a][j] += in.signed_varint();
  const uint8_t flags = in.byte();
  if (first && flags != (kHighlightChanged | kHeldChanged))
    throw MotionError("the chunk's first frame lacks the highlighted or held blocks");
  if (flags & kHighlightChanged) {
    const uint64_t k = in.varint();
    if (k > 64) throw MotionError("a frame highlights " + std::to_string(k) + " blocks");
    state.highlighted.clear();
    for (uint64_t i = 0; i < k; ++i) state.highlighted.push_back(static_cast<uint32_t>(in.varint()));
  }
  if (flags & kHeldChanged)
    for (int a = 0; a < kNumArms; ++a) state.held[a] = static_cast<int64_t>(in.varint());
}

std::string deflate_bytes(const std::string& raw) {
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string out;
  put_varint(out, raw.size());
  const size_t head = out.size();
  out.resize(head + size);
  const int rc = compress2(reinterpret_cast<Bytef*>(out.data() + head), &size,
                           reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()), 6);
  if (rc != Z_OK) throw std::runtime_error("zlib: cannot compress the motion (" + std::to_string(rc) + ")");
  out.resize(head + size);
  return out;
}

std::string inflate_bytes(const std::string& packed) {
  Reader head(packed);
  const uint64_t raw_size = head.varint();
  if (raw_size > kMaxChunkBytes) throw MotionError("the chunk claims " + std::to_string(raw_size) + " bytes");
  size_t skip = 0;
  while (static_cast<uint8_t>(packed[skip]) & 0x80) ++skip;
  ++skip;
  std::string raw(raw_size, '\0');
  uLongf size = static_cast<uLongf>(raw_size);
  const int rc = uncompress(reinterpret_cast<Bytef*>(raw.data()), &size,
                            reinterpret_cast<const Bytef*>(packed.data() + skip),
                            static_cast<uLong>(packed.size() - skip));
  if (rc == Z_DATA_ERROR) throw MotionError("the compressed frames are corrupted or cut off");
  if (rc == Z_BUF_ERROR) throw MotionError("the compressed frames are cut off or longer than they claim");
  if (rc != Z_OK) throw MotionError("zlib cannot decompress the frames (" + std::to_string(rc) + ")");
  if (size != raw_size) throw MotionError("the frames are shorter than they claim");
  return raw;
}

MotionChunk encode_chunk(const std::vector<MotionFrame>& frames) {
  std::string raw;
  put_varint(raw, frames.size());
  QFrame prev;
  for (size_t i = 0; i < frames.size(); ++i) {
    QFrame q = quantize(frames[i]);
    encode_frame(raw, q, i ? &prev : nullptr, i ? prev.step : frames.front().step);
    prev = std::move(q);
  }
  MotionChunk c;
  c.from_step = frames.front().step;
  c.to_step = frames.back().step;
  c.frames = static_cast<int>(frames.size());
  c.data = base64_encode(deflate_bytes(raw));
  return c;
}

}  // namespace

uint64_t motion_frame_step(int64_t k, int rate, double dt) {
  const auto n = std::llround(static_cast<double>(k) / (rate * dt));
  return static_cast<uint64_t>(std::max<int64_t>(1, n));
}

MotionFrame motion_frame(const WorldSnapshot& snap, const std::vector<uint32_t>& highlighted) {
  MotionFrame f;
  f.step = snap.step;
  f.blocks.reserve(snap.blocks.size());
  for (const BlockState& b : snap.blocks)
    f.blocks.push_back({b.id.index, b.X_WB.translation(), Eigen::Quaterniond(b.X_WB.linear()), b.size});
  std::sort(f.blocks.begin(), f.blocks.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  for (int a = 0; a < kNumArms; ++a) {
    f.q[a] = snap.arms[a].joints.q;
    if (snap.arms[a].held) f.held[a] = snap.arms[a].held->index;
  }
  f.highlighted = highlighted;
  return f;
}

std::optional<MotionChunk> MotionEncoder::add(const MotionFrame& frame) {
  if (!pending_.empty() && frame.step <= pending_.back().step)
    throw std::logic_error("motion frames must come in step order");
  pending_.push_back(frame);
  if (static_cast<int>(pending_.size()) < format_.chunk_frames) return std::nullopt;
  return flush();
}

std::optional<MotionChunk> MotionEncoder::flush() {
  if (pending_.empty()) return std::nullopt;
  MotionChunk c = encode_chunk(pending_);
  pending_.clear();
  return c;
}

std::vector<MotionFrame> decode_motion_chunk(const MotionChunk& chunk) {
  const std::string where = chunk.line ? "motion at line " + std::to_string(chunk.line) : "motion chunk";
  try {
    const auto packed = base64_decode(chunk.data);
    if (!packed || packed->empty()) throw MotionError("data is not base64");
    const std::string raw = inflate_bytes(*packed);
    Reader in(raw);
    const uint64_t n = in.varint();
    if (n != static_cast<uint64_t>(chunk.frames))
      throw MotionError("holds " + std::to_string(n) + " frames, the line says " + std::to_string(chunk.frames));
    std::vector<MotionFrame> frames;
    frames.reserve(n);
    QFrame state;
    for (uint64_t i = 0; i < n; ++i) {
      decode_frame(in, state, i == 0, i ? state.step : chunk.from_step);
      frames.push_back(dequantize(state));
    }
    if (!in.done()) throw MotionError("bytes left after the last frame");
    if (frames.empty() || frames.back().step != chunk.to_step)
      throw MotionError("the last frame is not at the line's step " + std::to_string(chunk.to_step));
    return frames;
  } catch (const MotionError& e) {
    throw MotionError(where + ": " + e.what());
  }
}

MotionTrack::MotionTrack(std::vector<MotionChunk> chunks) : chunks_(std::move(chunks)) {
  for (size_t i = 0; i < chunks_.size(); ++i) {
    if (chunks_[i].frames < 1 || chunks_[i].to_step < chunks_[i].from_step)
      throw MotionError("motion chunk " + std::to_string(i) + ": no frames");
    if (i && chunks_[i].from_step <= chunks_[i - 1].to_step)
      throw MotionError("motion chunk " + std::to_string(i) + " overlaps the one before");
  }
}

uint64_t MotionTrack::first_step() const { return chunks_.empty() ? 0 : chunks_.front().from_step; }
uint64_t MotionTrack::last_step() const { return chunks_.empty() ? 0 : chunks_.back().to_step; }

const std::vector<MotionFrame>& MotionTrack::decoded(size_t chunk) const {
  auto it = cache_.find(chunk);
  if (it != cache_.end()) return it->second;
  if (cache_order_.size() >= 2) {
    cache_.erase(cache_order_.front());
    cache_order_.erase(cache_order_.begin());
  }
  cache_order_.push_back(chunk);
  return cache_[chunk] = decode_motion_chunk(chunks_[chunk]);
}

MotionFrame MotionTrack::sample(double step) const {
  if (chunks_.empty()) throw MotionError("the session has no recorded motion");
  step = std::clamp(step, static_cast<double>(first_step()), static_cast<double>(last_step()));
  // the chunk holding the last frame at or before `step`
  auto it = std::upper_bound(chunks_.begin(), chunks_.end(), step,
                             [](double s, const MotionChunk& c) { return s < static_cast<double>(c.from_step); });
  const size_t c = static_cast<size_t>(it - chunks_.begin()) - 1;
  const std::vector<MotionFrame>& frames = decoded(c);
  auto fa = std::upper_bound(frames.begin(), frames.end(), step,
                             [](double s, const MotionFrame& f) { return s < static_cast<double>(f.step); });
  const MotionFrame a = *(fa - 1);
  if (static_cast<double>(a.step) == step) return a;
  MotionFrame b;
  if (fa != frames.end()) b = *fa;
  else if (c + 1 < chunks_.size()) b = decoded(c + 1).front();
  else return a;
  const double s = (step - static_cast<double>(a.step)) / static_cast<double>(b.step - a.step);
  MotionFrame out = a;
  size_t j = 0;
  for (MotionBlock& blk : out.blocks) {
    while (j < b.blocks.size() && b.blocks[j].id < blk.id) ++j;
    if (j == b.blocks.size() || b.blocks[j].id != blk.id) continue;
    const MotionBlock& nb = b.blocks[j];
    blk.p_W = (1 - s) * blk.p_W + s * nb.p_W;
    blk.q_WB = blk.q_WB.slerp(s, nb.q_WB);
  }
  for (int arm = 0; arm < kNumArms; ++arm) out.q[arm] = (1 - s) * a.q[arm] + s * b.q[arm];
  out.step = static_cast<uint64_t>(std::floor(step));
  return out;
}

// --- base64 ---

namespace {
constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
int base64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}
}  // namespace

std::string base64_encode(const std::string& bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = static_cast<uint8_t>(bytes[i]) << 16 | static_cast<uint8_t>(bytes[i + 1]) << 8 |
                       static_cast<uint8_t>(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(kAlphabet[(v >> (6 * k)) & 63]);
  }
  const size_t rest = bytes.size() - i;
  if (rest) {
    uint32_t v = static_cast<uint8_t>(bytes[i]) << 16;
    if (rest == 2) v |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(rest == 2 ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

std::optional<std::string> base64_decode(const std::string& text) {
  if (text.size() % 4) return std::nullopt;
  std::string out;
  out.reserve(text.size() / 4 * 3);
  for (size_t i = 0; i < text.size(); i += 4) {
    int v[4];
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + k];
      if (c == '=' && i + 4 == text.size() && k >= 2) {
        v[k] = 0;
        ++pad;
        continue;
      }
      if (pad) return std::nullopt;  // data after padding
      v[k] = base64_value(c);
      if (v[k] < 0) return std::nullopt;
    }
    const uint32_t w = static_cast<uint32_t>(v[0] << 18 | v[1] << 12 | v[2] << 6 | v[3]);
    out.push_back(static_cast<char>(w >> 16));
    if (pad < 2) out.push_back(static_cast<char>((w >> 8) & 0xff));
    if (pad < 1) out.push_back(static_cast<char>(w & 0xff));
  }
  return out;
}

}  // namespace jenga::game
