#include "game/tower_rules.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace jenga::game {

const char* to_string(Refusal r) {
  switch (r) {
    case Refusal::kNone: return "ok";
    case Refusal::kUnknownBlock: return "unknown_block";
    case Refusal::kNotInTower: return "not_in_tower";
    case Refusal::kAboveLimit: return "above_limit";
    case Refusal::kInPlay: return "in_play";
    case Refusal::kTowerFallen: return "tower_fallen";
  }
  return "unknown";
}

std::string describe(Refusal r, uint32_t block, const std::string& detail) {
  std::ostringstream s;
  s << "block " << block << ": ";
  switch (r) {
    case Refusal::kNone: s << "may be taken"; break;
    case Refusal::kUnknownBlock: s << "there is no such block"; break;
    case Refusal::kNotInTower: s << "is not in the tower"; break;
    case Refusal::kAboveLimit:
      s << "only blocks below the highest completed level may be taken";
      break;
    case Refusal::kInPlay: s << "is the block in play"; break;
    case Refusal::kTowerFallen: s << "the tower has fallen, the game is over"; break;
  }
  if (!detail.empty()) s << " (" << detail << ")";
  return s.str();
}

TowerRules::TowerRules(const TowerDef& tower, const SceneDef& scene, const std::vector<BlockPose>& built)
    : tower_(tower), scene_(scene) {
  for (const BlockPose& b : built) {
    if (b.slot < 0 || b.slot >= kBlocksPerLevel || b.level < 0)
      throw std::invalid_argument("tower layout: block " + std::to_string(b.id) + " has no valid place");
    if (!at_.emplace(std::make_pair(b.level, b.slot), b.id).second)
      throw std::invalid_argument("tower layout: two blocks in level " + std::to_string(b.level) +
                                  " slot " + std::to_string(b.slot));
    slot_of_[b.id] = LevelSlot{b.level, b.slot};
  }
}

std::optional<LevelSlot> TowerRules::slot_of(uint32_t id) const {
  auto it = slot_of_.find(id);
  if (it == slot_of_.end()) return std::nullopt;
  return it->second;
}

std::optional<uint32_t> TowerRules::block_at(LevelSlot p) const {
  auto it = at_.find({p.level, p.slot});
  if (it == at_.end()) return std::nullopt;
  return it->second;
}

int TowerRules::top_level() const {
  int top = -1;
  for (const auto& [place, id] : at_) top = std::max(top, place.first);
  return top;
}

bool TowerRules::level_complete(int level) const {
  for (int s = 0; s < kBlocksPerLevel; ++s)
    if (!at_.count({level, s})) return false;
  return true;
}

int TowerRules::highest_complete_level() const {
  for (int l = top_level(); l >= 0; --l)
    if (level_complete(l)) return l;
  return -1;
}

Refusal TowerRules::legality(uint32_t id) const {
  auto it = slot_of_.find(id);
  if (it == slot_of_.end()) return Refusal::kUnknownBlock;
  if (in_play_.count(id)) return Refusal::kInPlay;
  if (discarded_.count(id)) return Refusal::kNotInTower;
  if (!it->second) return Refusal::kNotInTower;
  if (it->second->level >= highest_complete_level()) return Refusal::kAboveLimit;
  return Refusal::kNone;
}

std::vector<uint32_t> TowerRules::legal_blocks() const {
  std::vector<uint32_t> out;
  for (const auto& [id, place] : slot_of_)
    if (legality(id) == Refusal::kNone) out.push_back(id);
  return out;
}

LevelSlot TowerRules::next_placement() const {
  const auto filled = [&](int level, int slot) { return at_.count({level, slot}) || reserved_.count({level, slot}); };
  int top = top_level();
  for (const auto& [place, id] : reserved_) top = std::max(top, place.first);
  if (top >= 0) {
    // middle first: a single block in the middle stands; then the sides
    for (int s : {1, 0, 2})
      if (!filled(top, s)) return {top, s};
  }
  return {top + 1, 1};
}

void TowerRules::reserve(uint32_t id, LevelSlot p) {
  if (!in_play_.count(id)) throw std::invalid_argument("reserve: block " + std::to_string(id) + " is not in play");
  if (at_.count({p.level, p.slot}) || reserved_.count({p.level, p.slot}))
    throw std::invalid_argument("reserve: slot taken");
  std::erase_if(reserved_, [&](const auto& r) { return r.second == id; });
  reserved_[{p.level, p.slot}] = id;
}

double TowerRules::level_center_z(int level) const {
  return scene_.pedestal_top_z() + (level + 0.5) * tower_.height;
}

Eigen::Isometry3d TowerRules::slot_pose(LevelSlot place) const {
  // the nominal layout of a tower one level taller than `place` holds its pose
  TowerDef taller = tower_;
  taller.levels = place.level + 1;
  SceneDef scene = scene_;
  scene.max_levels = std::max(scene.max_levels, taller.levels);
  const std::vector<BlockPose> layout = nominal_tower_layout(taller, scene);
  for (const BlockPose& b : layout)
    if (b.level == place.level && b.slot == place.slot) return b.X_WB;
  throw std::logic_error("slot_pose: no such slot in the nominal layout");
}

void TowerRules::take(uint32_t id) {
  auto it = slot_of_.find(id);
  if (it == slot_of_.end() || !it->second) throw std::invalid_argument("take: block not in the tower");
  at_.erase({it->second->level, it->second->slot});
  it->second.reset();
  in_play_.insert(id);
}

TowerRules TowerRules::without(uint32_t id) const {
  TowerRules out = *this;
  out.take(id);
  return out;
}

void TowerRules::place(uint32_t id, LevelSlot p) {
  auto it = slot_of_.find(id);
  if (it == slot_of_.end()) throw std::invalid_argument("place: unknown block");
  if (at_.count({p.level, p.slot})) throw std::invalid_argument("place: slot taken");
  const auto r = reserved_.find({p.level, p.slot});
  if (r != reserved_.end() && r->second != id) throw std::invalid_argument("place: slot reserved for another block");
  std::erase_if(reserved_, [&](const auto& e) { return e.second == id; });
  at_[{p.level, p.slot}] = id;
  it->second = p;
  in_play_.erase(id);
}

void TowerRules::discard(uint32_t id) {
  if (!in_play_.count(id)) throw std::invalid_argument("discard: block " + std::to_string(id) + " is not in play");
  in_play_.erase(id);
  std::erase_if(reserved_, [&](const auto& e) { return e.second == id; });
  discarded_.insert(id);
}

FallReport TowerRules::check_fall(const std::map<uint32_t, Eigen::Isometry3d>& X_WB) const {
  FallReport out;
  const Eigen::Vector2d centre = scene_.pedestal_center;
  const double half = 0.5 * tower_.length + kFootprintMargin;
  for (const auto& [id, place] : slot_of_) {
    if (!place) continue;  // in play or discarded: exempt
    auto pose = X_WB.find(id);
    if (pose == X_WB.end()) continue;
    const Eigen::Vector3d p = pose->second.translation();
    const double drop = level_center_z(place->level) - p.z();
    std::ostringstream why;
    if (drop > kFallDrop) {
      why << "block " << id << " of level " << place->level << " dropped " << std::lround(drop * 1000)
          << " mm";
    } else if (std::abs(p.x() - centre.x()) > half || std::abs(p.y() - centre.y()) > half) {
      why << "block " << id << " of level " << place->level << " left the tower's footprint";
    } else {
      continue;
    }
    out.fallen = true;
    out.block = id;
    out.reason = why.str();
    return out;
  }
  return out;
}

std::set<uint32_t> blocks_in_levels(const TowerRules& rules, int lo, int hi, uint32_t block) {
  std::set<uint32_t> out = {block};
  for (int level = lo; level <= hi; ++level)
    for (int slot = 0; slot < kBlocksPerLevel; ++slot)
      if (const auto id = rules.block_at({level, slot})) out.insert(*id);
  return out;
}

}  // namespace jenga::game
