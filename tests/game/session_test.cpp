#include "game/session.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace jenga::game {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("jenga_session_test_" + name + "_" + std::to_string(::getpid()))).string();
}

SessionHeader header() {
  SessionHeader h;
  h.build = build_identity();
  h.seed = 42;
  h.ode_seed = 7;
  h.mode = "autoplay";
  h.hash_every = 100;
  h.tower = {{"levels", 18}};
  h.scene = {{"name", "default"}};
  return h;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string write_sample(const std::string& name, bool close) {
  const std::string path = temp_path(name);
  SessionWriter w(path, header());
  w.command(0, {{"op", "select"}, {"block", 4}});
  w.hash(100, 0x0123456789abcdefULL);
  w.turn(150, {{"outcome", "standing"}});
  if (close) w.close(200);
  return path;
}

TEST(Session, RoundTrip) {
  const std::string path = write_sample("roundtrip", true);
  const Session s = read_session(path);
  EXPECT_TRUE(s.complete);
  EXPECT_EQ(s.header.seed, 42u);
  EXPECT_EQ(s.header.mode, "autoplay");
  ASSERT_EQ(s.entries.size(), 4u);
  EXPECT_EQ(s.entries[0].type, EntryType::kCommand);
  EXPECT_EQ(s.entries[0].body["block"], 4);
  EXPECT_EQ(s.entries[1].hash, 0x0123456789abcdefULL);
  EXPECT_EQ(s.entries[2].body["outcome"], "standing");
  EXPECT_EQ(s.entries[3].type, EntryType::kEnd);
}

TEST(Session, MissingFile) {
  try {
    read_session("/nonexistent/x.jsonl");
    FAIL();
  } catch (const SessionError& e) {
    EXPECT_EQ(e.kind(), SessionError::Kind::kMissing);
  }
}

TEST(Session, NoEndLineIsTruncated) {
  const std::string path = write_sample("noend", false);
  try {
    read_session(path);
    FAIL();
  } catch (const SessionError& e) {
    EXPECT_EQ(e.kind(), SessionError::Kind::kTruncated);
  }
  EXPECT_FALSE(read_session(path, true).complete);
}

TEST(Session, CutLastLineIsTruncated) {
  const std::string full = slurp(write_sample("cut", true));
  const std::string cut = full.substr(0, full.size() - 9);  // into the end line
  try {
    parse_session(cut, "cut.jsonl");
    FAIL();
  } catch (const SessionError& e) {
    EXPECT_EQ(e.kind(), SessionError::Kind::kTruncated) << e.what();
  }
}

TEST(Session, GarbageInTheMiddleIsCorruptAndNamesTheLine) {
  std::string text = slurp(write_sample("garbage", true));
  const size_t second = text.find('\n') + 1;
  text.insert(second, "{not json\n");
  try {
    parse_session(text, "g.jsonl");
    FAIL();
  } catch (const SessionError& e) {
    EXPECT_EQ(e.kind(), SessionError::Kind::kCorrupt);
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
}

TEST(Session, OtherFormatVersionIsRefused) {
  std::string text = slurp(write_sample("version", true));
  const std::string needle = "\"format\":2";
  text.replace(text.find(needle), needle.size(), "\"format\":3");
  try {
    parse_session(text, "v.jsonl");
    FAIL();
  } catch (const SessionError& e) {
    EXPECT_EQ(e.kind(), SessionError::Kind::kVersion);
    EXPECT_NE(std::string(e.what()).find("version 3"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("recorded by"), std::string::npos) << e.what();
  }
}

TEST(Session, StepsGoingBackwardsAreCorrupt) {
  const std::string text = slurp(write_sample("back", true));
  std::string bad = text;
  const size_t pos = bad.find("\"step\":150");
  bad.replace(pos, 10, "\"step\":50 ");
  EXPECT_THROW(parse_session(bad, "b.jsonl"), SessionError);
}

TEST(Session, WriterRejectsDecreasingSteps) {
  SessionWriter w(temp_path("dec"), header());
  w.hash(10, 1);
  EXPECT_THROW(w.hash(5, 2), std::logic_error);
}

TEST(Session, HashHex) {
  EXPECT_EQ(hash_to_hex(0xabcULL), "0000000000000abc");
  EXPECT_EQ(hash_from_hex("0000000000000abc"), 0xabcULL);
  EXPECT_FALSE(hash_from_hex("xyz").has_value());
  EXPECT_FALSE(hash_from_hex("000000000000ABCG").has_value());
}

}  // namespace
}  // namespace jenga::game
