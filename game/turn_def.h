// The numbers of one physical turn, with documented defaults (Box2D-style).
// Forces come from the physics probe of DESIGN.md: a loose middle block
// resists a 20 mm/s push with about 0.6 N, a load-bearing edge block with
// about 2 N; the tight threshold sits between them.
#pragma once

#include <cstdint>

namespace jenga::game {

struct TurnDef {
  // pusher
  double approach_clearance = 0.015;  // m between the stick tip and the block's end face before the push
  // m the block is pushed out (the far end protrudes by this); it slides on
  // about 4 mm after the stick stops, and 35 mm in all keeps its centre of
  // mass over the level below (half the footprint, 38 mm), so it cannot tip
  double push_depth = 0.031;
  double push_slide = 0.005;          // m the block may slide on after the stick stops (the take is planned for both)
  double push_speed = 0.020;          // m/s, the probe's speed (through the tight window)
  double push_speed_out = 0.040;      // m/s for the rest of the push, once the block gives
  // N: above this early in the push the block is "tight". The threshold
  // grows with the levels above the block: near the top a loaded block drags
  // the light levels above it off the tower at well under 1 N, while deep in
  // the tower the weight above pins them and a firmer push is safe
  double tight_force = 0.2;            // N at the top level
  double tight_force_per_level = 0.12; // N more per level above the block
  // N, the most it grows to: a 2.2 N push at the bottom shook a placed
  // block off the top of a 23-level tower
  double tight_force_max = 2.0;
  double tight_window = 0.015;        // m of push travel during which "tight" is judged
  double abort_force = 4.0;           // N: above this at any time the push stops (tower at risk)
  // the tower watched while the arms act on it (game/skills/tower_watch.h):
  // a push or a pull stops and backs off when another block slides or tilts
  // more than this since it began (the tolerances rock a block by under 1 mm;
  // a loose level above a pushed block is dragged 1-3 mm; the falls seen
  // without the watch had moved a neighbour 6-27 mm first)
  double watch_moved = 0.004;  // m
  double watch_tilt = 0.05;    // rad (about 3 degrees)
  // the pull watched too: when the level above comes along, the stacker puts
  // the block back and lets go (the turn is risky). Its limit is wider: a
  // light level above jiggles by 4 mm as the pull starts and then stays,
  // while one that is dragged along comes at the pull's speed, 30 mm/s
  bool watch_pull = true;
  double watch_pull_moved = 0.006;  // m
  // stacker
  double grip_inset = 0.0155;     // m from the protruding end to the cup centre (cup radius 10.5 mm)
  double hover = 0.030;           // m above a grip or place pose before descending
  double approach_out = 0.020;    // m the hover over a protruding end lies beyond it, away from the tower
  // m the cup stops short of the top face: the cup grips within 2 mm
  // (scene.json suction.engage_distance); pressing on the protruding end would
  // lever the blocks above off their level
  double standoff = 0.0005;
  // m beyond the tower's footprint the block is pulled: the carried block is
  // planned as a capsule whose end caps reach 14.6 mm past its end faces, and
  // the blocks above may have been dragged out a few mm by the pull; the lift
  // then rises 45 mm clear. Not more: for the even levels the pull runs
  // toward the stacker's base, and ~70 mm on from the footprint it meets a
  // singularity
  double pull_clearance = 0.030;
  double lift_extra = 0.015;      // m the lift after the pull rises above the hover height
  // m above the slot the block is released. 0: the cup lowers it (the last
  // 5 mm at 20 mm/s) onto the level below and lets go there. Released 2 mm
  // above (before 2026-12), it hit the top at ~0.2 m/s, woke the sleeping
  // tower under it at once, and the tower sank and sprang back by mm (autoplay
  // fell at the top while releasing, returning or settling)
  double place_drop = 0.0;
  double cartesian_speed = 0.08;  // m/s for descents, lifts and retreats
  double pull_speed = 0.030;      // m/s: the block slides out between loaded levels
  double grip_timeout = 0.5;      // s to wait for the grip
  double grip_retry_drop = 0.003; // m the cup comes down further when it has not gripped
  // timing of free moves, as fractions of the UR3 limits
  double velocity_scale = 0.7;
  double acceleration_scale = 0.7;
  // after the placement: until every block sleeps, at most this long
  double settle_max = 2.0;   // s
  double settle_min = 0.3;   // s
  int fall_check_every = 25; // steps between fall checks during the turn
  int plan_iterations = 20000;  // RRT-Connect budget per free move
  // the budget of each IK candidate's first try (SkillPlanner::search_free):
  // the candidates the planner can reach at all it reaches in under 100
  // iterations (measured: 318 free moves of two games and two hint runs, at
  // most 78); one walled off by the tower spends all of this. The whole
  // budget goes to those that ran out only when none got through. Sessions
  // recorded before this field gave a tenth of plan_iterations
  // (game/replay.cpp reads them so)
  int plan_first_iterations = 250;
  // autoplay queues its next push as soon as the block of the turn before is
  // in the cup, off the tower (the pusher sets off while the stacker carries).
  // Off by default: over 10 seeds x 24 turns 7 games fell with it, 4
  // without (scripts/autoplay-seeds.sh); a player's queued block always queues
  bool autoplay_queue = false;
  // a block whose centre, pushed out for the cup, would pass the edge of the
  // level under it (it would tip before the cup is on it) is refused before
  // anything moves. Sessions recorded before this field pushed it
  // (game/replay.cpp reads them so)
  bool refuse_tipping = true;
  // a push found tight or risky ends once the tower has settled after the
  // pusher backed out (asleep, or settle_max), and the referee looks: a
  // disturbed tower that falls meanwhile falls in this turn, and the next
  // turn never starts on a moving tower. Sessions recorded before this field
  // ended the turn as soon as the pusher was out (game/replay.cpp)
  bool settle_after_backoff = true;
  // plans keep off the joint limits: a goal a joint reaches right at a limit
  // is taken 2 pi round where that is within the limits (a line from there,
  // such as the rise after a release, would run into the limit), and an arm
  // the servos left just past a limit plans from the limit rather than
  // failing "start in collision". Sessions recorded before this field
  // planned without (game/replay.cpp)
  bool limit_room = true;
  // where a carry will start (the end of the lift, the block in the cup) is
  // checked before the take as the carry checks its start: the free move's
  // margin and 0.5 mm for the servos, not a straight line's finer margin.
  // Sessions recorded before this field checked it with the line's
  // (game/replay.cpp)
  bool carry_start_checked = true;
  // a push that left the block turned or shifted from where the take was
  // planned for it (game/skills/take_skill.h, pushed_astray), after which the
  // stacker cannot take it, ends risky with the words of both (the tower
  // moved under the robots: no penalty, choose another), both arms home, not
  // failed. Sessions recorded before this field ended such turns failed
  // (game/replay.cpp)
  bool astray_is_risky = true;
  // a push found tight or risky whose straight back-off cannot be planned
  // (it would start against a block the push moved) backs out along the
  // push with the blocks left out of the check, as after a failure, and ends
  // tight or risky once the pusher is home. Sessions recorded before this
  // field ended such turns failed (game/replay.cpp)
  bool backoff_recovers = true;
  // a cup roll counts as one that can place the block (plan_take) only if
  // the carry's hover over the slot has a non-singular IK solution with the
  // block also turned 2 degrees and shifted 2 mm along its length in the cup
  // either way: near the edge of the stacker's reach a roll whose exact pose
  // just has a solution lost it once the push had turned the block a degree.
  // Sessions recorded before this field counted any solution of the exact pose
  // (game/replay.cpp)
  bool place_check_margin = true;
  // a straight pull that meets a branch change, a joint limit or a
  // singularity near its end (it starts where the servos left the arm on the
  // block, not where the take's check planned it) is planned again a little
  // shorter, 4 then 8 mm, while the block's trailing end still clears the
  // tower by most of pull_clearance. Sessions recorded before this field
  // failed such turns (game/replay.cpp)
  bool pull_can_shorten = true;
  // before anything moves, a take also needs, from the cup roll it would
  // grip with, the carry's hover over the slot (either way round) and the
  // straight lines down into it clear of the tower as it stands, as the
  // carry will check them; a block without such a roll is refused. Sessions
  // recorded before this field took such blocks, and the carry failed ("no
  // IK solution from which the following straight moves stay clear of
  // singularities": the forearm met the top level at level 24)
  bool take_checks_carry = true;
};

// (recorded in a session's header: game/session_codec.h)

}  // namespace jenga::game
