#include "game/game_snapshot.h"

namespace jenga::game {

std::optional<CommandRefusal> GameSnapshot::can_select(uint32_t id) const {
  // an id the world has no block for: the policy's own answer for it
  if (id >= blocks.size()) return CommandRefusal{"unknown_block", describe(Refusal::kUnknownBlock, id)};
  return blocks[id].refusal;
}

std::vector<uint32_t> GameSnapshot::highlighted() const {
  std::vector<uint32_t> out;
  if (turn) out.push_back(turn->block);
  if (next) out.push_back(next->block);
  return out;
}

}  // namespace jenga::game
