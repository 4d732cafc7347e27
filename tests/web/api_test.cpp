// The request validators of web/api.cpp, without a server: each names the
// field that was wrong and answers the status and code the API documents.
#include "web/api.h"

#include <gtest/gtest.h>

#include "web/server.h"  // Eigen before httplib

#include <httplib.h>

namespace jenga::web {
namespace {

using nlohmann::json;

std::string code(const httplib::Response& res) {
  const json j = json::parse(res.body, nullptr, false);
  return j.is_discarded() ? "not json" : j["error"]["code"].get<std::string>();
}
std::string message(const httplib::Response& res) {
  return json::parse(res.body)["error"]["message"];
}

TEST(ParseObject, AcceptsObjectsOnly) {
  std::string error;
  EXPECT_TRUE(parse_object(R"({"block": 3})", error));
  for (const char* bad : {"", "[1]", "3", "null", "\"x\"", "{", "{\"a\":1,}", "{\"a\":NaN}",
                          "{\"a\":Infinity}", "{\"a\":\"\xff\"}"}) {
    error.clear();
    EXPECT_FALSE(parse_object(bad, error)) << bad;
    EXPECT_FALSE(error.empty()) << bad;
  }
}

TEST(ParseObject, RefusesDeepNestingAndHugeNumbers) {
  std::string error;
  std::string ok = std::string(kMaxJsonDepth - 1, '[') + std::string(kMaxJsonDepth - 1, ']');
  EXPECT_TRUE(parse_object("{\"a\":" + ok + "}", error)) << error;
  const std::string deep =
      std::string(kMaxJsonDepth + 1, '[') + std::string(kMaxJsonDepth + 1, ']');
  EXPECT_FALSE(parse_object("{\"a\":" + deep + "}", error));
  EXPECT_NE(error.find("nests deeper"), std::string::npos) << error;
  // a number JSON allows but a double cannot hold is an input error, not an exception
  EXPECT_FALSE(parse_object(R"({"a": 1e999})", error));
  EXPECT_NE(error.find("out of range"), std::string::npos) << error;
  EXPECT_TRUE(
      parse_object(R"({"a": 123456789012345678901234567890})", error));  // a double holds it
}

TEST(ParseBody, AnswersBadJson) {
  httplib::Request req;
  req.body = "{nope";
  httplib::Response res;
  json out;
  EXPECT_FALSE(parse_body(req, res, out));
  EXPECT_EQ(res.status, 400);
  EXPECT_EQ(code(res), "bad_json");
  EXPECT_EQ(res.get_header_value("Content-Type"), "application/json");
}

TEST(ReadBlockId, TypesAndRange) {
  httplib::Response res;
  EXPECT_EQ(read_block_id(json{{"block", 7}}, "block", res), 7u);
  for (const json& v : {json("7"), json(7.0), json(true), json(nullptr), json::array({7})}) {
    httplib::Response r;
    EXPECT_FALSE(read_block_id(json{{"block", v}}, "block", r)) << v;
    EXPECT_EQ(r.status, 400) << v;
    EXPECT_NE(message(r).find("block"), std::string::npos) << "names the field";
  }
  for (const json& v : {json(-1), json(1000001), json(18446744073709551615ull)}) {
    httplib::Response r;
    EXPECT_FALSE(read_block_id(json{{"block", v}}, "block", r)) << v;
    EXPECT_EQ(r.status, 404) << v;
    EXPECT_EQ(code(r), "unknown_block");
  }
}

TEST(ReadPixel, ShapeAndBounds) {
  httplib::Response res;
  const auto p = read_pixel(json{{"pixel", {10.5, 20}}}, "pixel", 320, 240, res);
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ(p->x(), 10.5);
  for (const json& v : {json("1,2"), json::array({1}), json::array({1, 2, 3}),
                        json::array({"a", 1}), json::object()}) {
    httplib::Response r;
    EXPECT_FALSE(read_pixel(json{{"pixel", v}}, "pixel", 320, 240, r)) << v;
    EXPECT_EQ(r.status, 400) << v;
  }
  for (const json& v : {json::array({320, 0}), json::array({0, 240}), json::array({-0.5, 3}),
                        json::array({1e308, 1})}) {
    httplib::Response r;
    EXPECT_FALSE(read_pixel(json{{"pixel", v}}, "pixel", 320, 240, r)) << v;
    EXPECT_EQ(r.status, 422) << v;
    EXPECT_EQ(code(r), "off_image");
  }
}

TEST(ReadInt, TypesAndRange) {
  httplib::Response res;
  EXPECT_EQ(read_int(json{{"levels", 5}}, "levels", 1, 23, res), 5);
  for (const json& v : {json(2.5), json(5.0), json("5"), json(nullptr)}) {
    httplib::Response r;
    EXPECT_FALSE(read_int(json{{"levels", v}}, "levels", 1, 23, r)) << v;
    EXPECT_EQ(r.status, 400) << v;
  }
  for (const json& v :
       {json(0), json(24), json(-9223372036854775807LL), json(18446744073709551615ull)}) {
    httplib::Response r;
    EXPECT_FALSE(read_int(json{{"levels", v}}, "levels", 1, 23, r)) << v;
    EXPECT_EQ(r.status, 422) << v;
    EXPECT_EQ(code(r), "out_of_range");
    EXPECT_NE(message(r).find("levels"), std::string::npos);
  }
}

TEST(ReadQueryNumber, NumbersOnly) {
  auto ask = [](const std::string& value, httplib::Response& r) {
    httplib::Request req;
    req.params.emplace("x", value);
    return read_query_number(req, "x", 0, 100, r);
  };
  httplib::Response res;
  EXPECT_EQ(ask("12.5", res), 12.5);
  for (const char* bad : {"", "abc", "NaN", "inf", "-inf", "1e999", "12abc", "1,2", " 3x"}) {
    httplib::Response r;
    EXPECT_FALSE(ask(bad, r)) << bad;
    EXPECT_EQ(r.status, 400) << bad;
  }
  for (const char* far : {"-1", "100.5", "1e300"}) {
    httplib::Response r;
    EXPECT_FALSE(ask(far, r)) << far;
    EXPECT_EQ(r.status, 422) << far;
  }
  httplib::Request none;
  httplib::Response r;
  EXPECT_FALSE(read_query_number(none, "x", 0, 100, r));
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(message(r).find("missing"), std::string::npos);
}

TEST(ReadView, EachFieldIsChecked) {
  OrbitView v;
  const OrbitView before = v;
  httplib::Response res;
  EXPECT_TRUE(
      read_view(json{{"azimuth", 0.5}, {"distance", 1.5}, {"target", {0, 0, 0.1}}}, v, res));
  EXPECT_DOUBLE_EQ(v.azimuth, 0.5);
  EXPECT_DOUBLE_EQ(v.distance, 1.5);
  const std::vector<std::pair<json, int>> bad = {
      {{{"azimuth", "left"}}, 400},     {{{"elevation", 2.0}}, 422},
      {{{"distance", 0.0}}, 422},       {{{"distance", 1e308}}, 422},
      {{{"target", {1, 2}}}, 400},      {{{"target", {0, 0, 3}}}, 422},
      {{{"target", {0, "z", 0}}}, 400}, {{{"azimuth", nullptr}}, 400}};
  for (const auto& [body, status] : bad) {
    OrbitView w = before;
    httplib::Response r;
    EXPECT_FALSE(read_view(body, w, r)) << body;
    EXPECT_EQ(r.status, status) << body;
  }
}

TEST(Sessions, IdsNeverNameOtherPaths) {
  const std::string dir = ::testing::TempDir();
  for (const char* id : {"../x.jsonl", "a/b.jsonl", ".hidden.jsonl", "x.json", "", "x.jsonl/..",
                         "..\\x.jsonl", "x.jsonl\n"})
    EXPECT_FALSE(session_path(dir, id)) << id;
  EXPECT_FALSE(session_path(dir, "absent.jsonl"));
}

}  // namespace
}  // namespace jenga::web
