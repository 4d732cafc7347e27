#include "planners/arm_checker.h"

#include <algorithm>

namespace jenga::planners {

ArmChecker::ArmChecker(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB, const CollisionWorld& world,
                       double inflation)
    : arm_(arm), X_WB_(X_WB), world_(world), inflation_(inflation) {}

namespace {
constexpr ArmChecker::Growth kNoGrowth{};
// a body's bound is grown by this when it picks the box parts its spheres test
// (CollisionWorld::box_parts): far above the rounding by which a transformed
// sphere may poke out of its transformed bound (~1e-16 m)
constexpr double kPartsPad = 1e-9;  // m
}  // namespace

bool ArmChecker::is_valid(const JointVector& q) const {
  count_check();
  return !check(q, kNoGrowth, true).collision();
}

CollisionReport ArmChecker::first_collision(const JointVector& q) const { return check(q, kNoGrowth, true); }

bool ArmChecker::is_free_grown(const JointVector& q, const Growth& grow) const {
  count_check();
  return !check(q, grow, false).collision();
}

bool ArmChecker::is_free_swept(const JointVector& q, const JointVector& D) const {
  count_check();
  return !check(q, kNoGrowth, false, &D).collision();
}

CollisionReport ArmChecker::check(const JointVector& q, const Growth& grow_in, bool limits, const JointVector* swept) const {
  CollisionReport rep;
  const ArmModel& model = *arm_.model;
  for (int i = 0; limits && i < kNumJoints; ++i) {
    if (!(q[i] >= model.limits[i].lower && q[i] <= model.limits[i].upper)) {
      rep.kind = CollisionReport::Kind::kJointLimit;
      rep.body = i;
      return rep;
    }
  }
  const BodyFrames f = body_frames(arm_, X_WB_, q);
  const double infl = inflation_;
  Growth grow = grow_in;
  if (swept) {
    grow = body_travel_bound(arm_, f, *swept);
    for (int b = 1; b < kNumBodies; ++b) grow[b] += kSweptSlack;
  }

  // world spheres, transformed on first use per body; plain storage left
  // uninitialised (a zeroed 512-sphere array cost more than the whole check)
  struct Raw {
    Eigen::Vector3d c;
    double r;
  };
  constexpr int kMaxBalls = 256;
  Raw local[kMaxBalls];
  std::vector<Raw> heap;
  if (arm_.balls.size() > kMaxBalls) heap.resize(arm_.balls.size());
  Raw* w = heap.empty() ? local : heap.data();
  std::array<bool, kNumBodies> ready{};
  std::array<Ball, kNumBodies> bound;
  for (int b = 0; b < kNumBodies; ++b) {
    const Body& body = arm_.bodies[b];
    bound[b] = {f.apply(body.joints, body.bound.c), body.bound.r + infl + grow[b]};
  }
  auto transform = [&](int b) {
    if (ready[b]) return;
    const Body& body = arm_.bodies[b];
    const Eigen::Matrix3d& R = f.R[body.joints];
    const Eigen::Vector3d& p = f.p[body.joints];
    const double g = infl + grow[b];
    for (int s = body.first; s < body.first + body.count; ++s) w[s] = {R * arm_.balls[s].c + p, arm_.balls[s].r + g};
    ready[b] = true;
  };

  // against the world: distal bodies first, they meet obstacles most often.
  // The base stands on the table and never moves: it meets other arms only.
  for (int b = kToolBody; b >= 0; --b) {
    const Body& body = arm_.bodies[b];
    const uint32_t parts = b > 0 ? world_.box_parts(bound[b].c, bound[b].r + kPartsPad) : 0;
    const bool boxes = parts != 0 && world_.first_box_hit(bound[b].c, bound[b].r, parts) >= 0;
    const uint64_t groups = world_.may_touch_arm(bound[b].c, bound[b].r) ? world_.arm_groups(bound[b].c, bound[b].r) : 0;
    const bool arms = groups != 0;
    if (!boxes && !arms) continue;
    transform(b);
    for (int s = body.first; s < body.first + body.count; ++s) {
      if (boxes) {
        const int hit = world_.first_box_hit(w[s].c, w[s].r, parts);
        if (hit >= 0) {
          rep.kind = CollisionReport::Kind::kBox;
          rep.body = b;
          rep.other = hit;
          return rep;
        }
      }
      if (arms) {
        const auto hit = world_.first_arm_hit(w[s].c, w[s].r, groups);
        if (hit[0] >= 0) {
          rep.kind = CollisionReport::Kind::kArm;
          rep.body = b;
          rep.other = hit[0];
          rep.other_body = hit[1];
          return rep;
        }
      }
    }
  }

  // self-collision between the non-adjacent pairs (arm_spheres.h), on the
  // capsules themselves, each grown by the inflation
  // Two stages per capsule: its enclosing sphere (the home midpoint moved,
  // padded by kPartsPad for the rounding against the ends' midpoint), then
  // its end points, only for capsules whose spheres meet
  struct Seg {
    Eigen::Vector3d a, b, mid;
    double r, reach;  // radius; half length + radius (the enclosing sphere about mid)
  };
  constexpr int kMaxCaps = 64;
  Seg segs[kMaxCaps];
  std::array<bool, kNumBodies> caps_ready{};
  bool ends_ready[kMaxCaps];
  const bool caps_fit = arm_.capsules.size() <= kMaxCaps;
  auto capsules = [&](int b) {
    if (caps_ready[b]) return;
    const Body& body = arm_.bodies[b];
    const Eigen::Matrix3d& R = f.R[body.joints];
    const Eigen::Vector3d& p = f.p[body.joints];
    const double g = infl + grow[b];
    for (int c = body.cap_first; c < body.cap_first + body.cap_count; ++c) {
      const Capsule& cap = arm_.capsules[c];
      segs[c].mid = R * arm_.capsule_mid[c] + p;
      segs[c].r = cap.radius + g;
      segs[c].reach = arm_.capsule_half_length[c] + cap.radius + g + kPartsPad;
      ends_ready[c] = false;
    }
    caps_ready[b] = true;
  };
  auto ends = [&](int c, int b) {
    if (ends_ready[c]) return;
    const Body& body = arm_.bodies[b];
    const Eigen::Matrix3d& R = f.R[body.joints];
    const Eigen::Vector3d& p = f.p[body.joints];
    segs[c].a = R * arm_.capsules[c].a + p;
    segs[c].b = R * arm_.capsules[c].b + p;
    ends_ready[c] = true;
  };
  for (const auto& [a, b] : arm_.self_pairs) {
    const double s = bound[a].r + bound[b].r;
    if ((bound[a].c - bound[b].c).squaredNorm() >= s * s) continue;
    const Body& A = arm_.bodies[a];
    const Body& B = arm_.bodies[b];
    if (caps_fit) {
      capsules(a);
      capsules(b);
      for (int i = A.cap_first; i < A.cap_first + A.cap_count; ++i)
        for (int j = B.cap_first; j < B.cap_first + B.cap_count; ++j) {
          // the capsules' enclosing spheres first
          const double e = segs[i].reach + segs[j].reach;
          if ((segs[i].mid - segs[j].mid).squaredNorm() >= e * e) continue;
          ends(i, a);
          ends(j, b);
          const double t = segs[i].r + segs[j].r;
          if (segment_distance2(segs[i].a, segs[i].b, segs[j].a, segs[j].b) < t * t) {
            rep.kind = CollisionReport::Kind::kSelf;
            rep.body = a;
            rep.other = b;
            return rep;
          }
        }
      continue;
    }
    // more capsules than the stack holds: the spheres, which cover them
    transform(a);
    transform(b);
    for (int i = A.first; i < A.first + A.count; ++i)
      for (int j = B.first; j < B.first + B.count; ++j) {
        const double t = w[i].r + w[j].r;
        if ((w[i].c - w[j].c).squaredNorm() < t * t) {
          rep.kind = CollisionReport::Kind::kSelf;
          rep.body = a;
          rep.other = b;
          return rep;
        }
      }
  }
  return rep;
}

std::string describe(const CollisionReport& r, const ArmModel& model, const CollisionWorld& world) {
  auto body_name = [&](int b) { return b == kToolBody ? std::string("tool") : model.links[b].name; };
  switch (r.kind) {
    case CollisionReport::Kind::kNone:
      return "no collision";
    case CollisionReport::Kind::kJointLimit:
      return "joint " + std::to_string(r.body + 1) + " outside its limits";
    case CollisionReport::Kind::kSelf:
      return body_name(r.body) + " against " + body_name(r.other);
    case CollisionReport::Kind::kBox: {
      const ObstacleBox& b = world.boxes()[r.other];
      return body_name(r.body) + " against box '" + (b.name.empty() ? std::to_string(b.id) : b.name) + "'";
    }
    case CollisionReport::Kind::kArm: {
      const ObstacleArm& a = world.arms()[r.other];
      return body_name(r.body) + " against arm '" + a.name + "' body " + std::to_string(r.other_body);
    }
  }
  return "unknown";
}

}  // namespace jenga::planners
