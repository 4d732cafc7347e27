// Lab mode's routes (issue 9): POST /api/ik (ik_routes.cpp), POST /api/plan,
// GET /api/plans/{id} (plan_routes.cpp), POST /api/lab/jog, POST
// /api/lab/overlays, GET /api/lab/pick, GET /api/lab (lab_routes.cpp).
#pragma once

#include "web/routes.h"
#include "web/runtime.h"

namespace jenga::web {

// all of them: the two below, then lab mode's own
void register_lab_routes(Router& router);
void register_ik_routes(Router& router);
void register_plan_routes(Router& router);

}  // namespace jenga::web
