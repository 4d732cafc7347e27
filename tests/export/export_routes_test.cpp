// The export routes on a real server (runtime, router, job runner, a child
// jenga): queue, poll, download; and the refusals as HTTP errors.
#include "tests/web/test_server.h"
// (the project's headers come first: see test_server.h)
#include <gtest/gtest.h>

#include <fstream>

#include "engine/video/video_reader.h"
#include "tests/export/fixture.h"
#include "web/export_routes.h"

namespace jenga::web {
namespace {

using nlohmann::json;

// polling a job: a liveness bound, not a speed target
constexpr int kMaxPolls = 3000;  // x 20 ms

class ExportRoutes : public ::testing::Test {
 protected:
  void SetUp() override {
    // recorded before the server starts: two ODE worlds stepping on two
    // threads of one process crash ODE (why export jobs run in a child)
    test::record_fixture(fixture_.file("s.jsonl"));
    ServerOptions so;
    so.jenga_executable = JENGA_BIN;
    ts_ = std::make_unique<testing::TestServer>("export_routes", testing::small_runtime(), so);
    std::filesystem::copy_file(fixture_.file("s.jsonl"), ts_->dir / "s.jsonl");
  }
  json get_json(const std::string& path, int expect) {
    auto c = ts_->client();
    const auto r = c.Get(path.c_str());
    EXPECT_TRUE(r);
    if (!r) return {};
    EXPECT_EQ(r->status, expect) << path << " " << r->body;
    return json::parse(r->body);
  }
  std::pair<int, json> post(const std::string& path, const std::string& body) {
    auto c = ts_->client();
    const auto r = c.Post(path.c_str(), body, "application/json");
    if (!r) return {0, {}};
    return {r->status, json::parse(r->body)};
  }
  json wait_finished(const std::string& id) {
    for (int i = 0; i < kMaxPolls; ++i) {
      const json s = get_json("/api/exports/" + id, 200);
      if (s["state"] != "queued" && s["state"] != "running") return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    throw std::runtime_error("export did not finish");
  }
  test::TempDir fixture_;
  std::unique_ptr<testing::TestServer> ts_;
};

TEST_F(ExportRoutes, QueuePollAndDownloadTheVideo) {
  const auto [status, job] =
      post("/api/sessions/s.jsonl/export", R"({"width": 160, "height": 96, "fps": 10})");
  ASSERT_EQ(status, 202) << job.dump();
  EXPECT_EQ(job["session"], "s.jsonl");
  EXPECT_EQ(job["frames_total"], 12);
  const json done = wait_finished(job["id"]);
  ASSERT_EQ(done["state"], "done") << done.dump();
  EXPECT_EQ(done["frames_done"], 12);
  auto c = ts_->client();
  const auto file = c.Get(done["file"].get<std::string>().c_str());
  ASSERT_TRUE(file);
  EXPECT_EQ(file->status, 200);
  EXPECT_EQ(file->get_header_value("Content-Type"), "video/mp4");
  EXPECT_EQ(file->get_header_value("Transfer-Encoding"), "chunked");  // streamed, not read whole
  EXPECT_NE(file->get_header_value("Content-Disposition").find("s.mp4"), std::string::npos);
  EXPECT_EQ(file->body.size(), done["bytes"].get<size_t>());
  const std::string copy = (ts_->dir / "downloaded.mp4").string();
  std::ofstream(copy, std::ios::binary) << file->body;
  const VideoInfo info = probe_video(copy);
  EXPECT_EQ(info.codec, "h264");
  EXPECT_EQ(info.width, 160);
  EXPECT_EQ(info.height, 96);
  EXPECT_EQ(info.frames, 12);
}

TEST_F(ExportRoutes, RefusalsAreJsonErrorsNamingWhatWasWrong) {
  auto refused = [&](const std::string& path, const std::string& body, int expect,
                     const std::string& words) {
    const auto [status, j] = post(path, body);
    EXPECT_EQ(status, expect) << path << " " << body << " " << j.dump();
    ASSERT_TRUE(j.contains("error")) << j.dump();
    EXPECT_NE(j["error"]["message"].get<std::string>().find(words), std::string::npos) << j.dump();
  };
  refused("/api/sessions/nope.jsonl/export", "{}", 404, "nope.jsonl");
  refused("/api/sessions/s.jsonl/export", R"({"width": 161, "height": 96})", 400, "size");
  refused("/api/sessions/s.jsonl/export", R"({"width": 100000})", 422, "width");
  refused("/api/sessions/s.jsonl/export", R"({"fps": 0})", 422, "fps");
  refused("/api/sessions/s.jsonl/export", R"({"fps": "fast"})", 400, "fps");
  refused("/api/sessions/s.jsonl/export", R"({"distance": -1})", 422, "distance");
  refused("/api/sessions/s.jsonl/export", "{not json", 400, "");
  refused("/api/sessions/s.jsonl/export", R"({"source": "video"})", 400, "source");
  // the runtime's own recording is still open
  const std::string live = get_json("/api/state", 200)["session"];
  refused("/api/sessions/" + live + "/export", "{}", 409, "still being recorded");
  // unknown job, and a job that failed (its file cannot be downloaded)
  EXPECT_EQ(get_json("/api/exports/x1-99", 404)["error"]["code"], "unknown_export");
  {
    std::ifstream in(ts_->dir / "s.jsonl");
    std::ofstream out(ts_->dir / "t.jsonl");
    for (std::string l; std::getline(in, l);) {
      if (l.find("\"type\":\"hash\"") != std::string::npos &&
          l.find("\"step\":300") != std::string::npos) {
        const auto at = l.find("\"hash\":\"") + 8;
        l[at] = l[at] == '0' ? '1' : '0';
      }
      out << l << "\n";
    }
  }
  const auto [status, job] =
      post("/api/sessions/t.jsonl/export", R"({"width": 160, "height": 96, "fps": 10, "source": "replay"})");
  ASSERT_EQ(status, 202);
  EXPECT_EQ(job["source"], "replay");
  const json failed = wait_finished(job["id"]);
  EXPECT_EQ(failed["state"], "failed");
  EXPECT_NE(failed["error"].get<std::string>().find("hash differs"), std::string::npos)
      << failed.dump();
  const json nofile = get_json("/api/exports/" + job["id"].get<std::string>() + "/file", 409);
  EXPECT_EQ(nofile["error"]["code"], "export_not_done");
}

TEST_F(ExportRoutes, TheRoutesAreInTheOpenApiDocument) {
  const json doc = get_json("/api/openapi.json", 200);
  EXPECT_TRUE(doc["paths"].contains("/api/sessions/{id}/export"));
  EXPECT_TRUE(doc["paths"].contains("/api/exports/{job}"));
  EXPECT_TRUE(doc["paths"].contains("/api/exports/{job}/file"));
}

}  // namespace
}  // namespace jenga::web
