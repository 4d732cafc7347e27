// Loading and validating `assets/ur3.json` into an ArmModel. Kept apart from
// the kinematics (target jenga_robots_io) so that jenga_robots links Eigen only.
#pragma once

#include <stdexcept>
#include <string>

#include "robots/arm_model.h"

namespace jenga {

// a malformed model file: the message names the file and the field,
// e.g. "ur3.json: joints[1].axis: not a unit vector (norm 1.2)"
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// reads and validates a model file; throws ModelError
ArmModel load_arm_model(const std::string& path);
// parses model JSON text; `source` names it in errors
ArmModel parse_arm_model(const std::string& json_text, const std::string& source);

// the path of an asset: $JENGA_ASSETS/name if set, else the source tree's assets/
std::string asset_path(const std::string& name);

// the default UR3 model from assets/ur3.json
const ArmModel& default_arm_model();

}  // namespace jenga
