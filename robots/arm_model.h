// The constant model of one UR3 (MuJoCo's mjModel idea): screw axes, home
// poses, limits, link inertia and geometry, tool frames. One `const ArmModel`
// is shared by both arms; each arm's joint state is a separate value.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "robots/types.h"

namespace jenga {

struct JointLimits {
  double lower = 0.0;         // rad
  double upper = 0.0;         // rad
  double velocity = 0.0;      // rad/s
  double acceleration = 0.0;  // rad/s^2
  double torque = 0.0;        // N m
};

// a capsule: segment a-b swept by a sphere of `radius`, in the link frame
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

enum class VisualKind { kCylinder, kBox, kSphere };

// a shape to draw, in the link frame. Cylinders run from a to b.
struct VisualShape {
  VisualKind kind = VisualKind::kCylinder;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // cylinder end / box or sphere centre
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  // cylinder end
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box full extents
  double radius = 0.0;
  std::string material;  // "link", "joint_cap", "tool", ...
};

// link i is moved by joints 1..i; link 0 is the fixed base
struct LinkDef {
  std::string name;
  double mass = 0.0;                                        // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();            // in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity();    // about the com, link axes
  std::vector<Capsule> collision;                           // the link's collision shape
  std::vector<VisualShape> visual;
};

// an end effector: a fixed offset from the flange plus its geometry
struct ToolDef {
  std::string name;
  Eigen::Isometry3d X_FT = Eigen::Isometry3d::Identity();  // tool frame in the flange frame
  double mass = 0.0;
  std::vector<Capsule> collision;  // in the flange frame
  std::vector<VisualShape> visual;  // in the flange frame
};

struct ArmModel {
  std::string name;
  // space-frame screw axes at the zero configuration, S_i = [a_i; -a_i x p_i]
  std::array<Twist, kNumJoints> S_s;
  std::array<Eigen::Vector3d, kNumJoints> joint_axis;   // a_i
  std::array<Eigen::Vector3d, kNumJoints> joint_point;  // p_i
  std::array<std::string, kNumJoints> joint_name;
  std::array<JointLimits, kNumJoints> limits;
  // home pose (q = 0) of every link frame; [0] is the base, [6] the last wrist link.
  // Link frames sit on their joint's point with the base's orientation.
  std::array<Eigen::Isometry3d, kNumJoints + 1> M_link;
  // home pose of the flange (on the joint-6 axis, z along it)
  Eigen::Isometry3d M_flange = Eigen::Isometry3d::Identity();
  // the seed's home tool pose M, as printed in the report
  Eigen::Isometry3d M_seed = Eigen::Isometry3d::Identity();
  std::array<LinkDef, kNumJoints + 1> links;
  std::vector<ToolDef> tools;  // "flange" and "seed" always present

  // the tool named `name`; throws std::invalid_argument naming the known tools
  const ToolDef& tool(const std::string& name) const;
  bool within_limits(const JointVector& q) const;
};

}  // namespace jenga
