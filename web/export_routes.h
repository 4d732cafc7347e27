// The export routes (issue 8): POST /api/sessions/{id}/export queues a video
// export of a recorded session, GET /api/exports/{job} reports its progress,
// GET /api/exports/{job}/file streams the finished MP4 from disk.
#pragma once

#include "web/export_jobs.h"
#include "web/rooms.h"
#include "web/routes.h"
#include "web/runtime.h"

namespace jenga::web {

// `runtime` names the live session (refused: it is still being recorded)
// `rooms`: the default room's view is an export's default camera, and a
// session a room is recording cannot be exported yet
void register_export_routes(Router& router, ExportJobs& jobs, const Rooms& rooms);

}  // namespace jenga::web
