// The server's video exports (issue 8): a queue of export jobs and one worker
// thread that runs them, one at a time, off the sim and render threads.
//
// Each job runs `jenga export SESSION OUT.mp4 --progress-json ...` as a child
// process, and the worker reads its progress lines. A process of its own,
// because the replay steps an ODE world: ODE's QuickStep draws from one
// process-wide random seed (dRandSetSeed, not thread-local in Debian's
// libode), so a second world stepping on another thread of the server would
// race the live game's draws and break the bit-exact replay of both. The
// child also gets its own OSMesa context and a lower CPU priority (nice 10),
// so the live game keeps its pace, and a crash in it cannot take the server.
//
// The child writes OUT.mp4.part and renames it when complete; a failed or
// cancelled job leaves no file. Files go to <sessions_dir>/exports/.
// Shutdown (the destructor) stops the running child and joins the worker.
#pragma once

#include <sys/types.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <variant>

#include "engine/render/camera.h"
#include "web/session_export.h"

namespace jenga::web {

// this process's executable (/proc/self/exe), for `jenga serve`
std::string self_executable();

struct ExportJobsOptions {
  std::string sessions_dir = "sessions";
  // the jenga binary that runs `jenga export`; empty: exports are refused
  // (503), so a test binary embedding a Server never spawns itself
  std::string executable;
  int max_pending = 4;  // queued or running jobs at most; more are refused
  int max_kept = 64;    // finished jobs remembered for status and download
  int nice = 10;        // the child's CPU priority below the server's
};

// what a client asks for (POST /api/sessions/{id}/export)
struct ExportRequest {
  int width = 1280;
  int height = 720;
  int fps = 30;
  OrbitView view;
  ExportSource source = ExportSource::kAuto;  // the recorded motion when there is one
};

enum class JobState { kQueued, kRunning, kDone, kFailed, kCancelled };
const char* to_string(JobState s);

struct JobStatus {
  std::string id;
  std::string session;
  ExportRequest request;
  JobState state = JobState::kQueued;
  int64_t frames_done = 0;
  int64_t frames_total = 0;
  std::string error;   // failed: what the export said
  std::string file;    // done: the MP4's path
  uint64_t bytes = 0;  // done: its size
};
nlohmann::json to_json(const JobStatus& s);

// a request refused before it is queued: a machine-readable code, an HTTP status
struct JobRefusal {
  int status = 400;
  std::string code;
  std::string message;
};

class ExportJobs {
 public:
  explicit ExportJobs(const ExportJobsOptions& options);
  ~ExportJobs();  // cancels the running job, drops the queued ones, joins
  ExportJobs(const ExportJobs&) = delete;
  ExportJobs& operator=(const ExportJobs&) = delete;

  // checks the request (size, fps, camera, and that the session is readable,
  // complete and long enough) and queues it; the job's id, or why not.
  // `live_session` (the one being recorded) is refused: it is not complete.
  std::variant<std::string, JobRefusal> submit(const std::string& session_id,
                                               const ExportRequest& request,
                                               const std::string& live_session = "");
  std::optional<JobStatus> status(const std::string& job) const;
  // stops the running child and ends every job; idempotent
  void shutdown();

  const ExportJobsOptions& options() const { return options_; }
  std::string exports_dir() const;

 private:
  struct Job;
  void run();
  void run_job(Job& job);

  ExportJobsOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::shared_ptr<Job>> queue_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::deque<std::string> finished_;  // ids, oldest first (for max_kept)
  uint64_t next_id_ = 1;
  pid_t child_ = 0;  // the running export, 0 when none
  bool running_ = false;  // a job left the queue and is not finished (its child may not exist yet)
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace jenga::web
