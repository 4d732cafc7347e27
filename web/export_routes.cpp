#include "web/export_routes.h"

#include <httplib.h>

#include <fstream>
#include <memory>

#include "engine/video/mp4_writer.h"
#include "web/api.h"

namespace jenga::web {

using nlohmann::json;

void register_export_routes(Router& r, ExportJobs& jobs, const Rooms& rooms) {
  const json job_schema = {
      {"type", "object"},
      {"properties",
       {{"id", {{"type", "string"}}},
        {"session", {{"type", "string"}}},
        {"state",
         {{"type", "string"}, {"enum", {"queued", "running", "done", "failed", "cancelled"}}}},
        {"frames_done", {{"type", "integer"}}},
        {"frames_total", {{"type", "integer"}}},
        {"progress", {{"type", "number"}, {"description", "0..1"}}},
        {"error", {{"type", "string"}, {"description", "failed or cancelled: why"}}},
        {"bytes", {{"type", "integer"}, {"description", "done: the file's size"}}},
        {"file", {{"type", "string"}, {"description", "done: where to download it"}}}}}};

  r.post(
      "/api/sessions/{id}/export",
      {{"summary",
        "Export a recorded session as an H.264 MP4 video (a job: poll it, then download)"},
       {"requestBody",
        json_body({{"type", "object"},
                   {"properties",
                    {{"width",
                      {{"type", "integer"},
                       {"minimum", kMinVideoSide},
                       {"maximum", kMaxVideoSide},
                       {"description", "pixels, even (default 1280)"}}},
                     {"height",
                      {{"type", "integer"},
                       {"minimum", kMinVideoSide},
                       {"maximum", kMaxVideoSide},
                       {"description", "pixels, even (default 720)"}}},
                     {"fps",
                      {{"type", "integer"},
                       {"minimum", kMinVideoFps},
                       {"maximum", kMaxVideoFps},
                       {"description", "default 30"}}},
                     {"azimuth",
                      {{"type", "number"}, {"description", "rad; the stream's view by default"}}},
                     {"elevation", {{"type", "number"}, {"description", "rad"}}},
                     {"distance", {{"type", "number"}, {"description", "m"}}},
                     {"source",
                      {{"type", "string"},
                       {"enum", {"auto", "motion", "replay"}},
                       {"description",
                        "auto (default): the recorded motion when the session has it; replay: "
                        "re-simulate with this build, hashes checked"}}}}}},
                  false)},
       {"responses",
        {{"202", json_response("the job is queued", job_schema)},
         {"400",
          error_response(
              "malformed request, or an impossible size, fps or camera (the message names it)")},
         {"404", error_response("no such session")},
         {"409", error_response("the session is still being recorded")},
         {"422",
          error_response("the session file is corrupt, truncated or of another format version")},
         {"429", error_response("too many exports waiting")},
         {"503", error_response(
                     "this server runs no export jobs (started without a jenga executable)")}}}},
      [&jobs, &rooms](const httplib::Request& req, httplib::Response& res) {
        json body = json::object();
        if (!req.body.empty() && !parse_body(req, res, body)) return;
        ExportRequest q;
        q.view = rooms.main()->view();  // what the default room shows
        if (body.contains("width")) {
          const auto v = read_int(body, "width", kMinVideoSide, kMaxVideoSide, res);
          if (!v) return;
          q.width = static_cast<int>(*v);
        }
        if (body.contains("height")) {
          const auto v = read_int(body, "height", kMinVideoSide, kMaxVideoSide, res);
          if (!v) return;
          q.height = static_cast<int>(*v);
        }
        if (body.contains("fps")) {
          const auto v = read_int(body, "fps", kMinVideoFps, kMaxVideoFps, res);
          if (!v) return;
          q.fps = static_cast<int>(*v);
        }
        if (!read_view(body, q.view, res)) return;
        if (body.contains("source")) {
          const json& src = body["source"];
          const std::string v = src.is_string() ? src.get<std::string>() : "";
          if (v == "auto") q.source = ExportSource::kAuto;
          else if (v == "motion") q.source = ExportSource::kMotion;
          else if (v == "replay") q.source = ExportSource::kReplay;
          else return set_error(res, 400, "bad_request", "source: expected auto, motion or replay");
        }
        const std::string session = req.matches[1];
        const auto answer = jobs.submit(session, q, rooms.is_live(session) ? session : "");
        if (const auto* refusal = std::get_if<JobRefusal>(&answer))
          return set_error(res, refusal->status, refusal->code, refusal->message);
        const auto status = jobs.status(std::get<std::string>(answer));
        set_json(res, 202, to_json(*status));
      });

  r.get("/api/exports/{job}",
        {{"summary", "An export job: state and progress"},
         {"responses",
          {{"200", json_response("the job", job_schema)}, {"404", error_response("no such job")}}}},
        [&jobs](const httplib::Request& req, httplib::Response& res) {
          const std::string id = req.matches[1];
          const auto status = jobs.status(id);
          if (!status) return set_error(res, 404, "unknown_export", "no export job '" + id + "'");
          set_json(res, 200, to_json(*status));
        });

  r.get(
      "/api/exports/{job}/file",
      {{"summary", "The finished MP4 of an export job, streamed from disk"},
       {"responses",
        {{"200",
          {{"description", "the video"},
           {"content", {{"video/mp4", {{"schema", {{"type", "string"}, {"format", "binary"}}}}}}}}},
         {"404", error_response("no such job")},
         {"409", error_response("the job has not finished, or failed")}}}},
      [&jobs](const httplib::Request& req, httplib::Response& res) {
        const std::string id = req.matches[1];
        const auto status = jobs.status(id);
        if (!status) return set_error(res, 404, "unknown_export", "no export job '" + id + "'");
        if (status->state != JobState::kDone)
          return set_error(res, 409, "export_not_done",
                           "export job '" + id + "' is " + to_string(status->state) +
                               (status->error.empty() ? "" : ": " + status->error));
        const std::string name = status->session.substr(0, status->session.rfind('.')) + ".mp4";
        if (!send_file(res, status->file, "video/mp4", name))
          return set_error(res, 404, "export_gone", "the file of export job '" + id + "' is gone");
      });
}

}  // namespace jenga::web
