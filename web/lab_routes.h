// Lab mode's routes (issue 9): POST /api/ik, POST /api/plan, GET
// /api/plans/{id}, POST /api/lab/jog, POST /api/lab/overlays, GET /api/lab.
#pragma once

#include "web/routes.h"
#include "web/runtime.h"

namespace jenga::web {

void register_lab_routes(Router& router, GameRuntime& runtime);

}  // namespace jenga::web
