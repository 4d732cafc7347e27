#include "web/export_jobs.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <regex>
#include <system_error>

#include "web/api.h"
#include "web/session_export.h"

extern char** environ;

namespace jenga::web {

namespace fs = std::filesystem;

struct ExportJobs::Job {
  JobStatus status;
  std::string session_path;
  std::string cancel_reason;
};

const char* to_string(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return "queued";
    case JobState::kRunning:
      return "running";
    case JobState::kDone:
      return "done";
    case JobState::kFailed:
      return "failed";
    case JobState::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

nlohmann::json to_json(const JobStatus& s) {
  nlohmann::json j = {
      {"id", s.id},
      {"session", s.session},
      {"state", to_string(s.state)},
      {"width", s.request.width},
      {"height", s.request.height},
      {"fps", s.request.fps},
      {"view", view_json(s.request.view)},
      {"source", to_string(s.request.source)},
      {"frames_done", s.frames_done},
      {"frames_total", s.frames_total},
      {"progress", s.frames_total > 0 ? static_cast<double>(s.frames_done) / s.frames_total : 0.0}};
  if (s.state == JobState::kFailed || s.state == JobState::kCancelled) j["error"] = s.error;
  if (s.state == JobState::kDone) {
    j["bytes"] = s.bytes;
    j["file"] = "/api/exports/" + s.id + "/file";
  }
  return j;
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

namespace {

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string stem(const std::string& id) {
  const auto dot = id.rfind('.');
  return dot == std::string::npos ? id : id.substr(0, dot);
}

}  // namespace

ExportJobs::ExportJobs(const ExportJobsOptions& options) : options_(options) {
  worker_ = std::thread([this] { run(); });
}

ExportJobs::~ExportJobs() {
  shutdown();
}

std::string ExportJobs::exports_dir() const {
  return (fs::path(options_.sessions_dir) / "exports").string();
}

void ExportJobs::shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (stop_ && !worker_.joinable()) return;
    stop_ = true;
    for (auto& job : queue_) {
      job->status.state = JobState::kCancelled;
      job->status.error = "the server stopped";
    }
    queue_.clear();
    // the worker sees the child's output end, reaps it and removes its .part
    if (child_ > 0) ::kill(child_, SIGTERM);
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

std::variant<std::string, JobRefusal> ExportJobs::submit(const std::string& session_id,
                                                         const ExportRequest& request,
                                                         const std::string& live_session) {
  if (options_.executable.empty())
    return JobRefusal{503, "exports_unavailable",
                      "this server runs no export jobs (no jenga executable)"};
  const auto path = session_path(options_.sessions_dir, session_id);
  if (!path) return JobRefusal{404, "unknown_session", "no session '" + session_id + "'"};
  if (!live_session.empty() && session_id == live_session)
    return JobRefusal{
        409, "session_live",
        "session '" + session_id + "' is still being recorded; start a new game to close it first"};
  // the same checks the export makes, answered now rather than by a failed job
  ExportOptions o;
  o.width = request.width;
  o.height = request.height;
  o.fps = request.fps;
  o.view = request.view;
  o.source = request.source;
  ExportPlan plan;
  try {
    // a session cut by a crash exports up to its last recorded frame
    const game::Session s = game::read_session(*path, /*allow_truncated=*/true);
    if (s.has_motion() && o.source != ExportSource::kReplay) check_motion(s);
    plan = plan_export(s, default_scene_def(), o);
  } catch (const game::SessionError& e) {
    return JobRefusal{422, "bad_session", std::string(e.kind_name()) + ": " + e.what()};
  } catch (const ExportError& e) {
    return JobRefusal{400, "invalid_export", e.what()};
  } catch (const std::exception& e) {
    return JobRefusal{422, "bad_session", e.what()};
  }
  std::lock_guard lock(mutex_);
  if (stop_) return JobRefusal{503, "stopping", "the server is stopping"};
  if (static_cast<int>(queue_.size()) + (running_ ? 1 : 0) >= options_.max_pending)
    return JobRefusal{
        429, "too_many_exports",
        "already " + std::to_string(options_.max_pending) + " exports waiting; try again later"};
  auto job = std::make_shared<Job>();
  job->status.id = "x" + std::to_string(::getpid()) + "-" + std::to_string(next_id_++);
  job->status.session = session_id;
  job->status.request = request;
  job->status.frames_total = plan.frames;
  job->status.file =
      (fs::path(exports_dir()) / (stem(session_id) + "_" + job->status.id + ".mp4")).string();
  job->session_path = *path;
  jobs_[job->status.id] = job;
  queue_.push_back(job);
  cv_.notify_all();
  return job->status.id;
}

std::optional<JobStatus> ExportJobs::status(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return it->second->status;
}

void ExportJobs::run() {
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      job = queue_.front();
      queue_.pop_front();
      job->status.state = JobState::kRunning;
      running_ = true;  // counted as pending from here, before its child exists
    }
    run_job(*job);
    std::lock_guard lock(mutex_);
    running_ = false;
    finished_.push_back(job->status.id);
    while (static_cast<int>(finished_.size()) > options_.max_kept) {
      jobs_.erase(finished_.front());
      finished_.pop_front();
    }
  }
}

void ExportJobs::run_job(Job& job) {
  auto fail = [&](JobState state, const std::string& why) {
    std::lock_guard lock(mutex_);
    job.status.state = state;
    job.status.error = why;
  };
  const std::string out = job.status.file;
  std::error_code ec;
  fs::create_directories(exports_dir(), ec);
  if (ec) return fail(JobState::kFailed, "cannot create " + exports_dir() + ": " + ec.message());
  if (options_.executable.empty())
    return fail(JobState::kFailed, "the jenga executable is unknown");

  const ExportRequest& r = job.status.request;
  const std::vector<std::string> args = {
      options_.executable,
      "export",
      job.session_path,
      out,
      "--size",
      std::to_string(r.width) + "x" + std::to_string(r.height),
      "--fps",
      std::to_string(r.fps),
      "--camera",
      number(r.view.azimuth * 180.0 / M_PI) + "," + number(r.view.elevation * 180.0 / M_PI) + "," +
          number(r.view.distance),
      "--target",
      number(r.view.target_W.x()) + "," + number(r.view.target_W.y()) + "," +
          number(r.view.target_W.z()),
      "--source",
      to_string(r.source),
      "--progress-json"};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  // the child's stdout and stderr both come down one pipe
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    return fail(JobState::kFailed, "pipe: " + std::string(std::strerror(errno)));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  // nothing else of the server's reaches the child: not its listening socket,
  // not its clients' connections (httplib does not mark them close-on-exec)
  posix_spawn_file_actions_addclosefrom_np(&actions, STDERR_FILENO + 1);
  pid_t pid = 0;
  int err = 0;
  {
    // spawned under the lock, so shutdown() either sees the child or stops us first
    std::lock_guard lock(mutex_);
    if (stop_) {
      err = ECANCELED;
    } else {
      err = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
      if (err == 0) child_ = pid;
    }
  }
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (err != 0) {
    ::close(fds[0]);
    return fail(err == ECANCELED ? JobState::kCancelled : JobState::kFailed,
                err == ECANCELED ? "the server stopped"
                                 : "cannot start " + args[0] + ": " + std::strerror(err));
  }
  ::setpriority(PRIO_PROCESS, static_cast<id_t>(pid), options_.nice);

  // progress lines until the child closes its end (it exits, or is stopped)
  std::string pending, last_words;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    pending.append(buf, static_cast<size_t>(n));
    size_t nl;
    while ((nl = pending.find('\n')) != std::string::npos) {
      const std::string line = pending.substr(0, nl);
      pending.erase(0, nl + 1);
      const auto j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_object() && j.contains("frames_done") && j["frames_done"].is_number_integer()) {
        std::lock_guard lock(mutex_);
        job.status.frames_done = j["frames_done"].get<int64_t>();
        if (j.contains("frames_total") && j["frames_total"].is_number_integer())
          job.status.frames_total = j["frames_total"].get<int64_t>();
      } else if (j.is_object() && j.contains("error") && j["error"].is_string()) {
        last_words = j["error"].get<std::string>();
      } else if (!j.is_object() && !line.empty()) {
        last_words = line;  // the command's own words on stderr
      }
    }
    if (pending.size() > 65536) pending.clear();  // not ours: no newline in sight
  }
  ::close(fds[0]);
  int wstatus = 0;
  while (::waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
  }
  bool stopped = false;
  {
    std::lock_guard lock(mutex_);
    child_ = 0;
    stopped = stop_;
  }
  const bool ok = WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0 && fs::is_regular_file(out, ec);
  if (!ok) {
    fs::remove(out + ".part", ec);  // a stopped child had no time to
    if (stopped) return fail(JobState::kCancelled, "the server stopped");
    if (last_words.empty())
      last_words = WIFSIGNALED(wstatus)
                       ? "the export was killed by signal " + std::to_string(WTERMSIG(wstatus))
                       : "the export failed";
    return fail(JobState::kFailed, last_words);
  }
  std::lock_guard lock(mutex_);
  job.status.state = JobState::kDone;
  job.status.bytes = fs::file_size(out, ec);
  job.status.frames_done = job.status.frames_total;
}

}  // namespace jenga::web
