#include "planners/arm_checker.h"

#include <algorithm>
#include <stdexcept>

#include "planners/arm_checker_detail.h"

namespace jenga::planners {

bool cpu_has_avx2() {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return has;
#else
  return false;
#endif
}

CheckPath best_check_path() { return cpu_has_avx2() ? CheckPath::kAvx2 : CheckPath::kScalar; }

namespace detail {

SphereLanes make_sphere_lanes(const ArmSpheres& arm) {
  SphereLanes out;
  constexpr int L = SphereLanes::kLanes;
  int groups = 0;
  for (int b = 0; b < kNumBodies; ++b) {
    out.first_group[b] = groups;
    groups += (arm.bodies[b].count + L - 1) / L;
  }
  out.first_group[kNumBodies] = groups;
  out.data.assign(static_cast<size_t>(groups) * SphereLanes::kGroupDoubles, 0.0);
  for (int b = 0; b < kNumBodies; ++b) {
    const Body& body = arm.bodies[b];
    for (int k = 0; k < (out.first_group[b + 1] - out.first_group[b]) * L; ++k) {
      // lanes past the body's last sphere repeat its first
      const Ball& ball = arm.balls[body.first + (k < body.count ? k : 0)];
      double* g = out.data.data() + static_cast<size_t>(out.first_group[b] + k / L) * SphereLanes::kGroupDoubles;
      g[0 * L + k % L] = ball.c.x();
      g[1 * L + k % L] = ball.c.y();
      g[2 * L + k % L] = ball.c.z();
      g[3 * L + k % L] = ball.r;
    }
  }
  return out;
}

}  // namespace detail

ArmChecker::ArmChecker(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB, const CollisionWorld& world,
                       double inflation)
    : arm_(arm),
      X_WB_(X_WB),
      world_(world),
      inflation_(inflation),
      path_(best_check_path()),
      lanes_(detail::make_sphere_lanes(arm)) {}

void ArmChecker::set_path(CheckPath path) {
  if (path == CheckPath::kAvx2 && !cpu_has_avx2())
    throw std::invalid_argument("ArmChecker::set_path: this CPU has no AVX2");
  path_ = path;
}

namespace {
constexpr ArmChecker::Growth kNoGrowth{};
using detail::kPartsPad;
}  // namespace

bool ArmChecker::is_valid(const JointVector& q) const {
  count_check();
  return !collides(q, kNoGrowth, true);
}

CollisionReport ArmChecker::first_collision(const JointVector& q) const { return check(q, kNoGrowth, true); }

bool ArmChecker::is_free_grown(const JointVector& q, const Growth& grow) const {
  count_check();
  return !collides(q, grow, false);
}

bool ArmChecker::is_free_swept(const JointVector& q, const JointVector& D) const {
  count_check();
  return !collides(q, kNoGrowth, false, &D);
}

bool ArmChecker::collides(const JointVector& q, const Growth& grow, bool limits, const JointVector* swept) const {
  if (path_ == CheckPath::kScalar) return check(q, grow, limits, swept).collision();
  CollisionReport rep;
  if (limits && outside_limits(q, rep)) return true;
  const detail::Posed posed = posed_at(q, grow, swept);
  return world_avx2(posed) || self(posed).collision();
}

CollisionReport ArmChecker::check(const JointVector& q, const Growth& grow, bool limits, const JointVector* swept) const {
  CollisionReport rep;
  if (limits && outside_limits(q, rep)) return rep;
  const detail::Posed posed = posed_at(q, grow, swept);
  rep = world_scalar(posed);
  if (rep.collision()) return rep;
  return self(posed);
}

bool ArmChecker::outside_limits(const JointVector& q, CollisionReport& rep) const {
  const ArmModel& model = *arm_.model;
  for (int i = 0; i < kNumJoints; ++i) {
    if (!(q[i] >= model.limits[i].lower && q[i] <= model.limits[i].upper)) {
      rep.kind = CollisionReport::Kind::kJointLimit;
      rep.body = i;
      return true;
    }
  }
  return false;
}

detail::Posed ArmChecker::posed_at(const JointVector& q, const Growth& grow_in, const JointVector* swept) const {
  // the frames built in place (no copy of their 84 doubles)
  detail::Posed out{body_frames(arm_, X_WB_, q), {}, {}};
  const BodyFrames& f = out.f;
  const double infl = inflation_;
  Growth& grow = out.grow;
  grow = grow_in;
  if (swept) {
    grow = body_travel_bound(arm_, f, *swept);
    for (int b = 1; b < kNumBodies; ++b) grow[b] += kSweptSlack;
  }
  for (int b = 0; b < kNumBodies; ++b) {
    const Body& body = arm_.bodies[b];
    out.bound[b] = {f.apply(body.joints, body.bound.c), body.bound.r + infl + grow[b]};
  }
  return out;
}

namespace {
// world spheres, transformed on first use per body; plain storage left
// uninitialised (a zeroed 512-sphere array cost more than the whole check)
struct Raw {
  Eigen::Vector3d c;
  double r;
};
constexpr int kMaxBalls = 256;
}  // namespace

CollisionReport ArmChecker::world_scalar(const detail::Posed& posed) const {
  CollisionReport rep;
  const BodyFrames& f = posed.f;
  const Growth& grow = posed.grow;
  const std::array<Ball, kNumBodies>& bound = posed.bound;
  const double infl = inflation_;
  Raw local[kMaxBalls];
  std::vector<Raw> heap;
  if (arm_.balls.size() > kMaxBalls) heap.resize(arm_.balls.size());
  Raw* w = heap.empty() ? local : heap.data();
  auto transform = [&](int b) {
    const Body& body = arm_.bodies[b];
    const Eigen::Matrix3d& R = f.R[body.joints];
    const Eigen::Vector3d& p = f.p[body.joints];
    const double g = infl + grow[b];
    for (int s = body.first; s < body.first + body.count; ++s) w[s] = {R * arm_.balls[s].c + p, arm_.balls[s].r + g};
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
  return rep;
}

CollisionReport ArmChecker::self(const detail::Posed& posed) const {
  CollisionReport rep;
  const BodyFrames& f = posed.f;
  const Growth& grow = posed.grow;
  const std::array<Ball, kNumBodies>& bound = posed.bound;
  const double infl = inflation_;
  // self-collision between the non-adjacent pairs (arm_spheres.h), on the
  // capsules themselves, each grown by the inflation
  // Three stages per capsule pair: their enclosing spheres (the home
  // midpoint moved, padded by kPartsPad for the rounding against the ends'
  // midpoint), then, with the end points moved, their bounding boxes, then
  // the exact segment distance
  struct Seg {
    Eigen::Vector3d a, b, mid;
    double r, reach;  // radius; half length + radius (the enclosing sphere about mid)
  };
  constexpr int kMaxCaps = detail::kMaxCapsules;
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
  // the capsules' bounding boxes (each grown by its radius and kPartsPad)
  // apart along a world axis: then the capsules are farther apart than the
  // sum of their radii by more than the pad, far above the rounding of
  // segment_distance2, which would clear the pair; skips three in four of its
  // calls on the game's configurations, branch-free
  auto boxes_apart = [](const Seg& x, const Seg& y) {
    const double gx = x.r + kPartsPad, gy = y.r + kPartsPad;
    bool apart = false;
    for (int k = 0; k < 3; ++k) {
      const double x_lo = std::min(x.a[k], x.b[k]) - gx, x_hi = std::max(x.a[k], x.b[k]) + gx;
      const double y_lo = std::min(y.a[k], y.b[k]) - gy, y_hi = std::max(y.a[k], y.b[k]) + gy;
      apart |= (x_lo > y_hi) | (y_lo > x_hi);
    }
    return apart;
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
  // more capsules than the stack holds: the spheres, which cover them
  std::vector<Raw> w;
  std::array<bool, kNumBodies> ready{};
  auto transform = [&](int b) {
    if (ready[b]) return;
    if (w.empty()) w.resize(arm_.balls.size());
    const Body& body = arm_.bodies[b];
    const Eigen::Matrix3d& R = f.R[body.joints];
    const Eigen::Vector3d& p = f.p[body.joints];
    const double g = infl + grow[b];
    for (int s = body.first; s < body.first + body.count; ++s) w[s] = {R * arm_.balls[s].c + p, arm_.balls[s].r + g};
    ready[b] = true;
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
          if (boxes_apart(segs[i], segs[j])) continue;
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
