// A World with a small tower and the arms' collision spheres, without a Game:
// what the skill tests build a skill on.
#pragma once

#include "engine/physics/world.h"
#include "game/tower_rules.h"
#include "game/turn_def.h"
#include "planners/arm_spheres.h"
#include "robots/model_io.h"

namespace jenga::game::testing {

struct SkillWorld {
  ArmModel model = default_arm_model();
  SceneDef scene = default_scene_def();
  TowerDef tower = [this] {
    TowerDef t = scene.tower;
    t.levels = 8;  // the seed's 24-block tower
    t.seed = 3;
    return t;
  }();
  World world{model, scene, tower};
  TowerRules rules{world.tower(), world.scene(), world.initial_layout()};
  planners::ArmSpheres pusher_spheres = planners::build_arm_spheres(model, scene.arms[0].tool);
  planners::ArmSpheres stacker_spheres = planners::build_arm_spheres(model, scene.arms[1].tool);
  TurnDef def;

  // the block in the middle of `level`
  static uint32_t middle(int level) { return static_cast<uint32_t>(3 * level + 1); }
};

}  // namespace jenga::game::testing
