// jenga export as a user runs it: the executable, its exit codes, its words,
// and what it leaves on disk.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/video/video_reader.h"
#include "tests/export/fixture.h"

namespace jenga {
namespace {

using test::TempDir;

struct Ran {
  int code = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class CmdExport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    test::record_fixture(dir_->file("s.jsonl"));
  }
  static void TearDownTestSuite() { delete dir_; }

  // runs `jenga export ARGS` with stdout and stderr to files (not a terminal)
  Ran jenga(const std::string& args) {
    const std::string o = work_.file("stdout"), e = work_.file("stderr");
    const std::string cmd = std::string(JENGA_BIN) + " export " + args + " >" + o + " 2>" + e;
    const int status = std::system(cmd.c_str());
    Ran r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(o);
    r.err = slurp(e);
    std::filesystem::remove(o);
    std::filesystem::remove(e);
    return r;
  }
  // the fixture with one line changed by `edit` (line index, text)
  std::string edited(const std::function<void(std::vector<std::string>&)>& edit) {
    std::ifstream in(session());
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    edit(lines);
    const std::string path = work_.file("edited" + std::to_string(++edits_) + ".jsonl");
    std::ofstream out(path);
    for (const std::string& l : lines) out << l << "\n";
    return path;
  }
  static std::string session() { return dir_->file("s.jsonl"); }

  TempDir work_;
  int edits_ = 0;
  static TempDir* dir_;
};
TempDir* CmdExport::dir_ = nullptr;

TEST_F(CmdExport, WritesTheMp4AndASummaryQuietlyOffATerminal) {
  const std::string out = work_.file("a.mp4");
  const Ran r = jenga(session() + " " + out + " --size 96x64 --fps 5");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // no progress bar when stderr is not a terminal
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["ok"], true);
  EXPECT_EQ(j["frames"], 6);  // 1.2 s at 5 fps
  EXPECT_EQ(j["source"], "motion");  // drawn from the recorded motion
  EXPECT_EQ(j["cut"], false);
  const VideoInfo info = probe_video(out);
  EXPECT_EQ(info.codec, "h264");
  EXPECT_EQ(info.width, 96);
  EXPECT_EQ(info.height, 64);
  EXPECT_EQ(info.frames, 6);
  EXPECT_NEAR(info.duration_s, 1.2, 1e-9);
  EXPECT_FALSE(std::filesystem::exists(out + ".part"));
}

TEST_F(CmdExport, ProgressJsonReportsEveryFrame) {
  const Ran r = jenga(session() + " " + work_.file("p.mp4") +
                      " --size 96x64 --fps 5 --from 0.6 --progress-json");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  std::vector<nlohmann::json> progress;
  for (std::string l; std::getline(lines, l);) progress.push_back(nlohmann::json::parse(l));
  ASSERT_EQ(progress.size(), 4u);  // 3 frames, then the summary
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(progress[k]["frames_done"], k + 1);
    EXPECT_EQ(progress[k]["frames_total"], 3);
  }
  EXPECT_EQ(progress[3]["done"], true);
}

// a session cut short (the server killed, no end line, half a last line) is
// drawn up to its last recorded frame and said to be cut
TEST_F(CmdExport, ACutSessionExportsUpToItsLastFrame) {
  // no end line, and the last line cut in the middle (no newline after it)
  const std::string cut = edited([](auto& l) { l.pop_back(); });
  {
    std::ifstream in(cut);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.pop_back();
    const size_t last = text.rfind('\n') + 1;
    text.resize(last + (text.size() - last) / 2);
    std::ofstream(cut, std::ios::trunc) << text;
  }
  const std::string out = work_.file("cut.mp4");
  const Ran r = jenga(cut + " " + out + " --size 96x64 --fps 5");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["cut"], true);
  EXPECT_GE(j["frames"].get<int>(), 1);
  EXPECT_TRUE(std::filesystem::exists(out));
}

// two processes, one session: the same MP4, byte for byte
TEST_F(CmdExport, TwoExportsInTwoProcessesAreTheSameFile) {
  const std::string a = work_.file("a.mp4"), b = work_.file("b.mp4");
  ASSERT_EQ(jenga(session() + " " + a + " --size 176x96 --fps 10").code, 0);
  ASSERT_EQ(jenga(session() + " " + b + " --size 176x96 --fps 10").code, 0);
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  const std::string da((std::istreambuf_iterator<char>(fa)), std::istreambuf_iterator<char>());
  const std::string db((std::istreambuf_iterator<char>(fb)), std::istreambuf_iterator<char>());
  EXPECT_GT(da.size(), 1000u);
  EXPECT_TRUE(da == db);
}

TEST_F(CmdExport, FramesWritesPngs) {
  const std::string frames = work_.file("frames");
  const Ran r = jenga(session() + " --frames " + frames + " --size 96x64 --fps 5 --to 0.6");
  ASSERT_EQ(r.code, 0) << r.err;
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(frames))
    n += e.path().extension() == ".png";
  EXPECT_EQ(n, 3);
}

// each bad input: exit 2, a message naming what was wrong, no output file
TEST_F(CmdExport, BadInputIsExitTwoNamingTheProblemAndLeavesNoFile) {
  const std::string out = work_.file("bad.mp4");
  struct Case {
    std::string args, words;
  };
  const std::vector<Case> cases = {
      {work_.file("missing.jsonl") + " " + out, "missing"},
      {edited([](auto& l) { l[2] = "{\"type\": \"hash\", \"step\": oops"; }) + " " + out,
       "corrupt"},
      {edited([](auto& l) {
         for (auto& line : l)
           if (line.find("\"type\":\"motion\"") != std::string::npos) {
             line.replace(line.find("\"data\":\"") + 8, 4, "@@@@");  // not base64
             break;
           }
       }) + " " + out,
       "motion at line"},
      {edited([](auto& l) { l[0].replace(l[0].find("\"format\":2"), 10, "\"format\":99"); }) + " " +
           out,
       "version"},
      {session() + " " + out + " --size 0x0", "--size"},
      {session() + " " + out + " --source film", "--source"},
      {session() + " " + out + " --size 97x64", "--size"},
      {session() + " " + out + " --size big", "--size"},
      {session() + " " + out + " --fps 0", "--fps"},
      {session() + " " + out + " --fps 1000", "--fps"},
      {session() + " " + out + " --camera 10,20", "--camera"},
      {session() + " " + out + " --camera 0,0,-1", "--camera"},
      {session() + " " + out + " --from 1 --to 0.5", "--from"},
      {session() + " " + out + " --to 99", "--to"},
      {session() + " " + work_.file("no/such/dir/x.mp4"), "out"},
      {session() + " " + work_.path.string(), "out"},  // a directory
      {session() + " " + work_.file("x.mkv"), ".mp4"},
      {session(), "OUT.mp4 or --frames"},
  };
  for (const Case& c : cases) {
    const Ran r = jenga(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.words), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
    EXPECT_FALSE(std::filesystem::exists(out + ".part")) << c.args;
  }
}

TEST_F(CmdExport, AHashMismatchIsExitOneAndLeavesNoFile) {
  const std::string out = work_.file("m.mp4");
  // a recorded hash changed: the replay disagrees with the recording there
  const std::string tampered = edited([](auto& lines) {
    for (auto& l : lines)
      if (l.find("\"type\":\"hash\"") != std::string::npos &&
          l.find("\"step\":300") != std::string::npos) {
        const auto at = l.find("\"hash\":\"") + 8;
        l[at] = l[at] == '0' ? '1' : '0';
      }
  });
  const Ran r = jenga(tampered + " " + out + " --size 96x64 --fps 5 --source replay");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("diverges at step 300"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("hash differs"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".part"));
  // the recorded motion does not depend on the hashes: the default export draws it
  const Ran m = jenga(tampered + " " + out + " --size 96x64 --fps 5");
  EXPECT_EQ(m.code, 0) << m.err;
  EXPECT_TRUE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace jenga
