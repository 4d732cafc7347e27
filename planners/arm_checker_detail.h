// Internals of ArmChecker shared by its scalar path (arm_checker.cpp) and its
// SIMD path (arm_checker_avx2.cpp). Not for use outside planners/.
#pragma once

#include "planners/arm_checker.h"

namespace jenga::planners::detail {

// self-collision tests capsules when an arm has at most this many (on the
// stack), else the spheres that cover them
constexpr int kMaxCapsules = 64;
// the pad of a body's bound when it picks its box parts, and of a capsule's
// enclosing sphere: far above the rounding by which a transformed sphere may
// poke out of its transformed bound (~1e-16 m)
constexpr double kPartsPad = 1e-9;  // m

// the arm at one configuration, as the world and self tests want it
struct Posed {
  BodyFrames f;
  ArmChecker::Growth grow{};           // per body, on top of the inflation
  std::array<Ball, kNumBodies> bound;  // each body's bound, moved and grown
};

}  // namespace jenga::planners::detail
