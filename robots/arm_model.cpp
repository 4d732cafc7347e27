#include "robots/arm_model.h"

#include <stdexcept>

namespace jenga {

const ToolDef& ArmModel::tool(const std::string& tool_name) const {
  std::string known;
  for (const ToolDef& t : tools) {
    if (t.name == tool_name) return t;
    known += (known.empty() ? "" : ", ") + t.name;
  }
  throw std::invalid_argument("unknown tool '" + tool_name + "' (known: " + known + ")");
}

bool ArmModel::within_limits(const JointVector& q) const {
  for (int i = 0; i < kNumJoints; ++i) {
    if (!(q[i] >= limits[i].lower && q[i] <= limits[i].upper)) return false;
  }
  return true;
}

}  // namespace jenga
