// The server's export job runner against the real jenga executable.
#include "web/export_jobs.h"

#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "engine/video/video_reader.h"
#include "tests/export/fixture.h"

namespace jenga::web {
namespace {

using test::TempDir;

// a liveness bound for polling a job, not a speed target: an export of the
// fixture takes about a second; past this the runner is stuck
constexpr int kMaxPolls = 3000;  // x 20 ms
constexpr auto kPoll = std::chrono::milliseconds(20);

ExportRequest small() {
  ExportRequest q;
  q.width = 160;
  q.height = 96;
  q.fps = 10;
  return q;
}

class ExportJobsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    test::record_fixture(dir_.file("s.jsonl"));
    opts_.sessions_dir = dir_.path.string();
    opts_.executable = JENGA_BIN;
  }
  // the session with one recorded hash changed, as a new file
  std::string tampered() {
    std::ifstream in(dir_.file("s.jsonl"));
    std::ofstream out(dir_.file("t.jsonl"));
    for (std::string l; std::getline(in, l);) {
      if (l.find("\"step\":300,\"type\":\"hash\"") != std::string::npos ||
          (l.find("\"type\":\"hash\"") != std::string::npos &&
           l.find("\"step\":300") != std::string::npos)) {
        const auto at = l.find("\"hash\":\"") + 8;
        l[at] = l[at] == '0' ? '1' : '0';
      }
      out << l << "\n";
    }
    return "t.jsonl";
  }
  JobStatus wait_finished(ExportJobs& jobs, const std::string& id) {
    for (int i = 0; i < kMaxPolls; ++i) {
      const auto s = jobs.status(id);
      if (!s) throw std::runtime_error("job vanished");
      if (s->state != JobState::kQueued && s->state != JobState::kRunning) return *s;
      std::this_thread::sleep_for(kPoll);
    }
    throw std::runtime_error("job did not finish");
  }
  std::vector<std::string> exports_files() const {
    std::vector<std::string> v;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir_.path / "exports", ec))
      v.push_back(e.path().filename().string());
    return v;
  }
  TempDir dir_;
  ExportJobsOptions opts_;
};

TEST_F(ExportJobsTest, AJobExportsTheSessionIntoExports) {
  ExportJobs jobs(opts_);
  const auto answer = jobs.submit("s.jsonl", small());
  ASSERT_TRUE(std::holds_alternative<std::string>(answer));
  const std::string id = std::get<std::string>(answer);
  const JobStatus s = wait_finished(jobs, id);
  ASSERT_EQ(s.state, JobState::kDone) << s.error;
  EXPECT_EQ(s.frames_total, 12);
  EXPECT_EQ(s.frames_done, 12);
  EXPECT_EQ(std::filesystem::path(s.file).parent_path(), dir_.path / "exports");
  EXPECT_EQ(s.bytes, std::filesystem::file_size(s.file));
  const VideoInfo info = probe_video(s.file);
  EXPECT_EQ(info.codec, "h264");
  EXPECT_EQ(info.width, 160);
  EXPECT_EQ(info.frames, 12);
  EXPECT_EQ(exports_files().size(), 1u);  // no .part beside it
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j["state"], "done");
  EXPECT_EQ(j["progress"], 1.0);
  EXPECT_EQ(j["file"], "/api/exports/" + id + "/file");
}

TEST_F(ExportJobsTest, BadRequestsAreRefusedBeforeQueueingNamingWhy) {
  ExportJobs jobs(opts_);
  auto refusal = [&](const std::string& session, ExportRequest q, const std::string& live = "") {
    const auto a = jobs.submit(session, q, live);
    EXPECT_TRUE(std::holds_alternative<JobRefusal>(a)) << session;
    return std::holds_alternative<JobRefusal>(a) ? std::get<JobRefusal>(a) : JobRefusal{};
  };
  EXPECT_EQ(refusal("nope.jsonl", small()).status, 404);
  EXPECT_EQ(refusal("../s.jsonl", small()).status, 404);
  EXPECT_EQ(refusal("s.jsonl", small(), "s.jsonl").status, 409);  // still being recorded
  ExportRequest q = small();
  q.width = 161;
  JobRefusal r = refusal("s.jsonl", q);
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.message.find("size"), std::string::npos) << r.message;
  q = small();
  q.fps = 0;
  r = refusal("s.jsonl", q);
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.message.find("fps"), std::string::npos) << r.message;
  // a truncated file (no end line) and a corrupt one
  {
    std::ifstream in(dir_.file("s.jsonl"));
    std::ofstream cut(dir_.file("cut.jsonl")), bad(dir_.file("bad.jsonl"));
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    for (size_t i = 0; i + 1 < lines.size(); ++i) cut << lines[i] << "\n";
    bad << lines[0] << "\n{not json\n";
  }
  // a session cut short (a crash) is not refused: it exports up to its last frame
  EXPECT_TRUE(std::holds_alternative<std::string>(ExportJobs(opts_).submit("cut.jsonl", small())));
  r = refusal("bad.jsonl", small());
  EXPECT_EQ(r.status, 422);
  EXPECT_NE(r.message.find("corrupt"), std::string::npos) << r.message;
  EXPECT_TRUE(exports_files().empty());
}

TEST_F(ExportJobsTest, AMismatchFailsTheJobWithTheReplaysWordsAndNoFile) {
  ExportJobs jobs(opts_);
  ExportRequest q = small();
  q.source = ExportSource::kReplay;
  const auto answer = jobs.submit(tampered(), q);
  ASSERT_TRUE(std::holds_alternative<std::string>(answer));
  const JobStatus s = wait_finished(jobs, std::get<std::string>(answer));
  EXPECT_EQ(s.state, JobState::kFailed);
  EXPECT_NE(s.error.find("diverges at step 300"), std::string::npos) << s.error;
  EXPECT_TRUE(exports_files().empty());
}

// the child gets stdout and stderr only: a descriptor of the server's without
// close-on-exec (as httplib's sockets are) does not stay open in it
TEST_F(ExportJobsTest, TheChildInheritsNoOtherDescriptor) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);  // not O_CLOEXEC
  ExportJobs jobs(opts_);
  ExportRequest big;
  big.fps = 60;
  const std::string id = std::get<std::string>(jobs.submit("s.jsonl", big));
  for (int i = 0; i < kMaxPolls && jobs.status(id)->frames_done < 1; ++i)
    std::this_thread::sleep_for(kPoll);
  ASSERT_EQ(jobs.status(id)->state, JobState::kRunning);  // the child is alive now
  ::close(fds[1]);
  // with no writer left anywhere, the read end is at its end at once
  pollfd p{fds[0], POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 0), 1);
  EXPECT_TRUE(p.revents & POLLHUP);
  ::close(fds[0]);
  jobs.shutdown();
}

TEST_F(ExportJobsTest, WithoutAnExecutableExportsAreUnavailable) {
  opts_.executable.clear();
  ExportJobs jobs(opts_);
  const auto a = jobs.submit("s.jsonl", small());
  ASSERT_TRUE(std::holds_alternative<JobRefusal>(a));
  EXPECT_EQ(std::get<JobRefusal>(a).status, 503);
}

TEST_F(ExportJobsTest, PendingJobsAreCapped) {
  opts_.max_pending = 1;
  ExportJobs jobs(opts_);
  ASSERT_TRUE(std::holds_alternative<std::string>(jobs.submit("s.jsonl", small())));
  const auto second = jobs.submit("s.jsonl", small());
  ASSERT_TRUE(std::holds_alternative<JobRefusal>(second));
  EXPECT_EQ(std::get<JobRefusal>(second).status, 429);
}

TEST_F(ExportJobsTest, ShutdownStopsTheRunningExportAndLeavesNoFile) {
  ExportJobs jobs(opts_);
  ExportRequest big;  // 1280x720 at 60 fps: 72 frames, several seconds of work
  big.fps = 60;
  const std::string id = std::get<std::string>(jobs.submit("s.jsonl", big));
  const std::string queued = std::get<std::string>(jobs.submit("s.jsonl", small()));
  // wait until the child has written frames (it is mid-file), then stop
  for (int i = 0; i < kMaxPolls && jobs.status(id)->frames_done < 2; ++i)
    std::this_thread::sleep_for(kPoll);
  ASSERT_GE(jobs.status(id)->frames_done, 2);
  ASSERT_LT(jobs.status(id)->frames_done, 72);
  jobs.shutdown();
  EXPECT_EQ(jobs.status(id)->state, JobState::kCancelled);
  EXPECT_EQ(jobs.status(queued)->state, JobState::kCancelled);
  EXPECT_TRUE(exports_files().empty());  // neither the .mp4 nor its .part
  const auto after = jobs.submit("s.jsonl", small());
  ASSERT_TRUE(std::holds_alternative<JobRefusal>(after));
  EXPECT_EQ(std::get<JobRefusal>(after).status, 503);
}

}  // namespace
}  // namespace jenga::web
