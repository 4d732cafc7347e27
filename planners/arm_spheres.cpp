#include "planners/arm_spheres.h"

#include <algorithm>
#include <cmath>

namespace jenga::planners {

namespace {

// two sphere centres closer than this are merged into one (capsules of a link
// share end points); keeps the larger radius, so coverage is unchanged
constexpr double kSameCentre = 1e-9;  // m

// Rodrigues' rotation about a unit axis (Modern Robotics eq. 3.51)
Eigen::Matrix3d rotation(const Eigen::Vector3d& a, double theta) {
  const double s = std::sin(theta), c = std::cos(theta), v = 1.0 - c;
  Eigen::Matrix3d R;
  R << c + a.x() * a.x() * v, a.x() * a.y() * v - a.z() * s, a.x() * a.z() * v + a.y() * s,
      a.y() * a.x() * v + a.z() * s, c + a.y() * a.y() * v, a.y() * a.z() * v - a.x() * s,
      a.z() * a.x() * v - a.y() * s, a.z() * a.y() * v + a.x() * s, c + a.z() * a.z() * v;
  return R;
}

void add_unique(std::vector<Ball>& balls, int first, const Ball& b) {
  for (size_t i = first; i < balls.size(); ++i) {
    if ((balls[i].c - b.c).norm() < kSameCentre) {
      balls[i].r = std::max(balls[i].r, b.r);
      return;
    }
  }
  balls.push_back(b);
}

// the smallest sphere about the centroid of the centres that encloses them all
Ball enclosing(const std::vector<Ball>& balls, int first, int count) {
  Ball out;
  if (count == 0) return out;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i = 0; i < count; ++i) c += balls[first + i].c;
  c /= count;
  double r = 0.0;
  for (int i = 0; i < count; ++i) r = std::max(r, (balls[first + i].c - c).norm() + balls[first + i].r);
  out.c = c;
  out.r = r;
  return out;
}

// which unit axis +-e_k the joint turns about, or -1
int unit_axis(const Eigen::Vector3d& a) {
  int k = -1;
  for (int j = 0; j < 3; ++j)
    if (std::abs(a[j]) == 1.0) k = j;
  return k;
}

}  // namespace

std::vector<Ball> cover_capsule(const Capsule& capsule, const SphereOptions& options) {
  const double r = capsule.radius;
  const Eigen::Vector3d d = capsule.b - capsule.a;
  const double length = d.norm();
  const double excess = std::max(options.excess_ratio * r, options.min_excess);
  // the largest spacing for which sqrt(r^2 + (h/2)^2) <= r + excess
  const double h_max = 2.0 * std::sqrt((r + excess) * (r + excess) - r * r);
  const int intervals = std::max(1, static_cast<int>(std::ceil(length / h_max)));
  const double h = length / intervals;
  const double radius = std::sqrt(r * r + 0.25 * h * h);
  std::vector<Ball> out;
  if (length == 0.0) {
    out.push_back({capsule.a, r});
    return out;
  }
  for (int k = 0; k <= intervals; ++k)
    out.push_back({capsule.a + d * (static_cast<double>(k) / intervals), radius});
  return out;
}

ArmSpheres build_arm_spheres(const ArmModel& model, const std::string& tool_name,
                             const std::vector<Capsule>& attached, const SphereOptions& options) {
  ArmSpheres arm;
  arm.model = &model;
  const ToolDef& tool = model.tool(tool_name);
  for (int b = 0; b < kNumBodies; ++b) {
    Body& body = arm.bodies[b];
    body.first = static_cast<int>(arm.balls.size());
    body.joints = std::min(b, kNumJoints);
    // capsules in the body's frame, and that frame's home pose in the base frame
    std::vector<Capsule> capsules;
    Eigen::Isometry3d M;
    if (b < kToolBody) {
      capsules = model.links[b].collision;
      M = model.M_link[b];
    } else {
      capsules = tool.collision;
      capsules.insert(capsules.end(), attached.begin(), attached.end());
      M = model.M_flange;
    }
    body.cap_first = static_cast<int>(arm.capsules.size());
    for (const Capsule& cap : capsules) {
      for (const Ball& ball : cover_capsule(cap, options)) add_unique(arm.balls, body.first, {M * ball.c, ball.r});
      arm.capsules.push_back({M * cap.a, M * cap.b, cap.radius});
      arm.capsule_half_length.push_back(0.5 * (cap.b - cap.a).norm());
      arm.capsule_mid.push_back(0.5 * (arm.capsules.back().a + arm.capsules.back().b));
    }
    body.count = static_cast<int>(arm.balls.size()) - body.first;
    body.cap_count = static_cast<int>(arm.capsules.size()) - body.cap_first;
    body.bound = enclosing(arm.balls, body.first, body.count);
  }

  // lever arms: chain p_i -> p_{i+1} -> ... -> p_{k-1} -> centre for a body moved by joints 1..k
  for (int i = 0; i < kNumJoints; ++i) {
    double lever = 0.0;
    for (int b = i + 1; b < kNumBodies; ++b) {
      Body& body = arm.bodies[b];
      double chain = 0.0;
      for (int j = i; j + 1 < body.joints; ++j) chain += (model.joint_point[j + 1] - model.joint_point[j]).norm();
      const Eigen::Vector3d& last = model.joint_point[body.joints - 1];
      for (int s = 0; s < body.count; ++s)
        body.lever[i] = std::max(body.lever[i], chain + (arm.balls[body.first + s].c - last).norm());
      lever = std::max(lever, body.lever[i]);
    }
    arm.lever[i] = lever;
  }

  // self-collision pairs: non-adjacent bodies whose capsules do not already
  // touch at the home configuration (there they are neighbours by
  // construction, like the wrist links around joint 5; MoveIt's setup
  // assistant drops such "default collision" pairs the same way)
  for (int a = 0; a < kNumBodies; ++a) {
    for (int b = a + 2; b < kNumBodies; ++b) {
      bool touch = false;
      const Body& A = arm.bodies[a];
      const Body& B = arm.bodies[b];
      for (int i = 0; i < A.cap_count && !touch; ++i)
        for (int j = 0; j < B.cap_count && !touch; ++j) {
          const Capsule& x = arm.capsules[A.cap_first + i];
          const Capsule& y = arm.capsules[B.cap_first + j];
          touch = segment_distance2(x.a, x.b, y.a, y.b) < (x.radius + y.radius) * (x.radius + y.radius);
        }
      if (!touch) arm.self_pairs.push_back({a, b});
    }
  }
  for (int i = 0; i < kNumJoints; ++i) {
    arm.axis_index[i] = unit_axis(model.joint_axis[i]);
  }
  return arm;
}

namespace {

// the products of exponentials; `axis(i)` gives joint i's unit_axis
template <class AxisOf>
BodyFrames frames(const ArmModel& model, const Eigen::Isometry3d& X_WB, const JointVector& q, AxisOf axis) {
  BodyFrames f;
  f.R[0] = X_WB.linear();
  f.p[0] = X_WB.translation();
  for (int i = 0; i < kNumJoints; ++i) {
    // e^[S]q for a revolute joint about axis a through point x is [R, x - R x],
    // so P_i+1 = P_i e^[S]q has p_i+1 = p_i + R_i x - R_i+1 x
    const Eigen::Vector3d& a = model.joint_axis[i];
    const Eigen::Vector3d& x = model.joint_point[i];
    const int k = axis(i);
    if (k >= 0) {
      // an axis along +-e_k (every UR3 joint): R_i+1 keeps column k of R_i and
      // turns the other two, 12 products instead of a 3x3 product and Rodrigues
      // sin(-q) = -sin(q): one argument, so the compiler can fuse sin and cos
      const double s = a[k] * std::sin(q[i]), c = std::cos(q[i]);
      const int u = (k + 1) % 3, v = (k + 2) % 3;
      f.R[i + 1].col(k) = f.R[i].col(k);
      f.R[i + 1].col(u) = c * f.R[i].col(u) + s * f.R[i].col(v);
      f.R[i + 1].col(v) = c * f.R[i].col(v) - s * f.R[i].col(u);
    } else {
      f.R[i + 1] = f.R[i] * rotation(a, q[i]);
    }
    f.p[i + 1] = f.p[i] + f.R[i] * x - f.R[i + 1] * x;
  }
  return f;
}

}  // namespace

BodyFrames body_frames(const ArmModel& model, const Eigen::Isometry3d& X_WB, const JointVector& q) {
  return frames(model, X_WB, q, [&](int i) { return unit_axis(model.joint_axis[i]); });
}

BodyFrames body_frames(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB, const JointVector& q) {
  return frames(*arm.model, X_WB, q, [&](int i) { return arm.axis_index[i]; });
}

std::vector<Ball> world_balls(const ArmSpheres& arm, const Eigen::Isometry3d& X_WB,
                              const JointVector& q) {
  const BodyFrames f = body_frames(*arm.model, X_WB, q);
  std::vector<Ball> out(arm.balls.size());
  for (const Body& body : arm.bodies)
    for (int s = 0; s < body.count; ++s) {
      const Ball& b = arm.balls[body.first + s];
      out[body.first + s] = {f.apply(body.joints, b.c), b.r};
    }
  return out;
}

std::array<double, kNumBodies> body_travel_bound(const ArmSpheres& arm, const BodyFrames& f, const JointVector& D) {
  const ArmModel& model = *arm.model;
  // the axes at f: frame i carries the home axis a_i through p_i
  std::array<Eigen::Vector3d, kNumJoints> u, x;
  for (int i = 0; i < kNumJoints; ++i) {
    u[i] = f.R[i] * model.joint_axis[i];
    x[i] = f.apply(i, model.joint_point[i]);
  }
  std::array<double, kNumBodies> out{};
  for (int b = 1; b < kNumBodies; ++b) {
    const Body& body = arm.bodies[b];
    const Eigen::Vector3d c = f.apply(body.joints, body.bound.c);
    double g = 0.0, downstream = 0.0;  // sum_{j>i} D_j lever_j, from the wrist inward
    for (int i = body.joints - 1; i >= 0; --i) {
      const Eigen::Vector3d v = c - x[i];
      const double dist = (v - v.dot(u[i]) * u[i]).norm() + body.bound.r;
      g += D[i] * std::min(body.lever[i], dist + downstream);
      downstream += D[i] * body.lever[i];
    }
    out[b] = g;
  }
  return out;
}

double travel_bound_at(const ArmSpheres& arm, const JointVector& a, const JointVector& dq) {
  const ArmModel& model = *arm.model;
  const BodyFrames f = body_frames(model, Eigen::Isometry3d::Identity(), a);
  // the largest distance of a centre moved by joint i from axis i, at a
  std::array<double, kNumJoints> dist{};
  for (int b = 1; b < kNumBodies; ++b) {
    const Body& body = arm.bodies[b];
    for (int s = body.first; s < body.first + body.count; ++s) {
      const Eigen::Vector3d c = f.apply(body.joints, arm.balls[s].c);
      for (int i = 0; i < body.joints; ++i) {
        // axis i at a: frame i carries the home axis (a_i through p_i)
        const Eigen::Vector3d axis = f.R[i] * model.joint_axis[i];
        const Eigen::Vector3d v = c - f.apply(i, model.joint_point[i]);
        dist[i] = std::max(dist[i], (v - v.dot(axis) * axis).norm());
      }
    }
  }
  double d = 0.0, downstream = 0.0;  // sum_{j>i} |dq_j| lever_j, built from the wrist inward
  for (int i = kNumJoints - 1; i >= 0; --i) {
    d += std::abs(dq[i]) * std::min(arm.lever[i], dist[i] + downstream);
    downstream += std::abs(dq[i]) * arm.lever[i];
  }
  return d;
}

double segment_distance2(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                         const Eigen::Vector3d& q2) {
  // segments shorter than this are points (their direction is undefined)
  constexpr double kPoint = 1e-18;  // m^2
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kPoint && e <= kPoint) return r.squaredNorm();
  if (a <= kPoint) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kPoint) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).squaredNorm();
}

double travel_bound(const ArmSpheres& arm, const JointVector& dq) {
  double d = 0.0;
  for (int i = 0; i < kNumJoints; ++i) d += std::abs(dq[i]) * arm.lever[i];
  return d;
}

}  // namespace jenga::planners
