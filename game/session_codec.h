// The session's JSON (game/session.h's lines): what a game writes into its
// recording and reads back to replay it. The one place game/ makes JSON; the
// REST and event JSON is web/codec.h's, which reuses the turn record.
#pragma once

#include <nlohmann/json.hpp>

#include "engine/physics/scene_def.h"
#include "game/skills/build.h"
#include "game/turn.h"
#include "game/turn_def.h"

namespace jenga::game {

// every number of a turn, recorded in a session's header so that a game
// played with other numbers (`jenga play --tight-force ...`) replays as played;
// a field missing from the JSON keeps its default
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TurnDef, approach_clearance, push_depth, push_slide, push_speed, push_speed_out, tight_force, tight_force_per_level, tight_force_max, tight_window, abort_force, watch_moved, watch_tilt, watch_pull, watch_pull_moved, grip_inset, hover, approach_out, standoff, pull_clearance, lift_extra, place_drop, cartesian_speed, pull_speed, grip_timeout, grip_retry_drop, velocity_scale, acceleration_scale, settle_max, settle_min, fall_check_every, plan_iterations, plan_first_iterations, autoplay_queue, refuse_tipping, settle_after_backoff, limit_room, carry_start_checked, astray_is_risky, backoff_recovers, place_check_margin, pull_can_shorten, take_checks_carry)

// a turn's result as recorded (and as the REST API and the CLI print it)
nlohmann::json turn_result_json(const TurnResult& r);
// how a build went, recorded when it ends
nlohmann::json build_result_json(const BuildProgress& p);
// the tower's definition as recorded in the header
nlohmann::json tower_def_json(const TowerDef& t);

// the commands a session records
nlohmann::json select_command_json(uint32_t block, const std::string& source);
nlohmann::json move_arm_command_json(ArmId arm, const std::vector<JointVector>& waypoints, const std::string& source);

}  // namespace jenga::game
