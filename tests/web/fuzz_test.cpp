// Seeded hostile and malformed requests over raw TCP: bad JSON, deep
// nesting, invalid UTF-8, huge numbers, NaN tokens, wrong types, path
// traversal, bodies on GET, conflicting framing (smuggling style), oversized
// headers and bodies, garbage request lines. Every answer is a 4xx JSON
// error or, where HTTP itself is broken, a closed connection; never a second
// answer to bytes smuggled behind a refused request. The server stays up and
// the game state afterwards equals the state before (the runtime is paused:
// the world only changes through commands the server accepted).
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <random>
#include <set>

#include "tests/web/test_server.h"

namespace jenga::web {
namespace {

using nlohmann::json;
using testing::RawAnswer;
using testing::TestServer;

constexpr uint64_t kSeed = 20261212;
constexpr int kRequests = 1200;
constexpr size_t kMaxPayload = 8 * 1024;  // the server's body limit here
// how long a kept-open connection may stay silent before the test calls it
// hung (the server closes after a refusal at once; keep-alive would be 2 s)
constexpr std::chrono::milliseconds kSilence(1000);

// requests that, if they ever ran, would change the state: a new game, or a
// turn on block 0 (a legal block of the bottom level)
const std::string kSmuggledGame =
    "POST /api/game HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
    "Content-Length: 2\r\n\r\n{}";
const std::string kSmuggledSelect =
    "POST /api/select HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
    "Content-Length: 11\r\n\r\n{\"block\":0}";

struct Hostile {
  std::string kind;
  std::string bytes;
  // smuggling style: the connection stays open after the request, as a
  // pipelining client's would, so a server that read the hidden request as
  // the next one would answer it
  bool keep_open = false;
};

class Generator {
 public:
  explicit Generator(uint64_t seed) : rng_(seed) {}

  Hostile next() {
    using Make = Hostile (Generator::*)();
    static const Make makes[] = {&Generator::bad_json, &Generator::deep,    &Generator::bad_utf8,
                                 &Generator::numbers,  &Generator::types,   &Generator::traversal,
                                 &Generator::get_body, &Generator::framing, &Generator::oversized,
                                 &Generator::garbage,  &Generator::queries};
    Hostile h = (this->*makes[pick(std::size(makes))])();
    static const std::set<std::string> pipelined = {"get_body_smuggle",
                                                    "get_body_chunked",
                                                    "get_body_json",
                                                    "cl_te",
                                                    "te_cl",
                                                    "two_lengths",
                                                    "bad_length",
                                                    "bad_coding",
                                                    "two_codings",
                                                    "chunked_then_more"};
    h.keep_open = pipelined.count(h.kind) > 0;
    return h;
  }

 private:
  size_t pick(size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }
  template <class T>
  const T& one_of(const std::vector<T>& v) {
    return v[pick(v.size())];
  }
  std::string random_bytes(size_t n) {
    std::string s(n, '\0');
    for (char& c : s) c = static_cast<char>(pick(256));
    return s;
  }
  const std::string& post_target() {
    static const std::vector<std::string> t = {"/api/select", "/api/game", "/api/camera"};
    return one_of(t);
  }
  static std::string post(const std::string& path, const std::string& body,
                          const std::string& type = "application/json") {
    return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: " + type +
           "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
  }
  static std::string get(const std::string& target, const std::string& extra = "") {
    return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra + "\r\n";
  }
  // a POST body of `field`: `value` for the endpoint that reads that field
  static std::string field_post(const std::string& field, const std::string& value) {
    static const std::map<std::string, std::string> endpoint = {
        {"block", "/api/select"},     {"pixel", "/api/select"},    {"levels", "/api/game"},
        {"seed", "/api/game"},        {"mode", "/api/game"},       {"azimuth", "/api/camera"},
        {"elevation", "/api/camera"}, {"distance", "/api/camera"}, {"target", "/api/camera"}};
    return post(endpoint.at(field), "{\"" + field + "\":" + value + "}");
  }

  Hostile bad_json() {
    static const std::vector<std::string> bodies = {"",
                                                    "{",
                                                    "}",
                                                    "{\"block\":",
                                                    "{\"block\" 1}",
                                                    "{'block':1}",
                                                    "{block:1}",
                                                    "{\"block\":1,}",
                                                    "[1,2]",
                                                    "\"block\"",
                                                    "null",
                                                    "true",
                                                    "42",
                                                    "{\"block\":1}{\"block\":2}",
                                                    "{\"a\":[1,2}",
                                                    "{\"block\":0x10}",
                                                    "{\"block\":01}",
                                                    "{\"block\":+1}",
                                                    "{\"block\":.5}",
                                                    "\xef\xbb\xbf{}x",
                                                    "{\"block\":\"\\u12\"}",
                                                    "{\"block\":\"\\ud800\"}",
                                                    "{\"a\":\"unterminated}",
                                                    "/* c */ {}",
                                                    "{\"block\":1}\x00",
                                                    "{\"pixel\":[1,2]]}",
                                                    "{\"block\":tru}",
                                                    "{\"\":}"};
    std::string body = one_of(bodies);
    if (pick(4) == 0) body = random_bytes(1 + pick(200));                 // noise
    if (pick(5) == 0 && body.size() > 2) body.resize(pick(body.size()));  // cut short
    // "{}" parses: keep it malformed (cut short, an object is still an object)
    if (body.empty()) body = "{";
    // a cut can leave a whole object behind ({"block":1}{... -> {"block":1}): spoil it
    if (json::parse(body, nullptr, false).is_object()) body += ",";
    return {"bad_json", post(post_target(), body)};
  }

  Hostile deep() {
    const size_t depth = 17 + pick(20000);
    std::string body;
    if (pick(2) == 0) {
      body = "{\"block\":" + std::string(depth, '[') + std::string(depth, ']') + "}";
    } else {
      for (size_t i = 0; i < depth; ++i) body += "{\"a\":";
      body += "1" + std::string(depth, '}');
    }
    if (body.size() > kMaxPayload && pick(2) == 0) body.resize(kMaxPayload / 2);  // unbalanced
    return {"deep", post(post_target(), body)};
  }

  Hostile bad_utf8() {
    static const std::vector<std::string> bad = {
        "\xff",         "\xfe\xff",     "\xc0\xaf",
        "\xe0\x80\xaf", "\xed\xa0\x80", "\xf8\x88\x80\x80\x80",
        "\x80",         "\xc3",         "\xf4\x90\x80\x80"};
    static const std::vector<std::string> fields = {"block", "mode", "pixel", "azimuth"};
    const std::string s = "\"a" + one_of(bad) + "b\"";
    if (pick(3) == 0) return {"bad_utf8", post(post_target(), "{" + s + ":1}")};  // in a key
    return {"bad_utf8", field_post(one_of(fields), s)};
  }

  Hostile numbers() {
    static const std::vector<std::string> values = {"1e999",
                                                    "-1e999",
                                                    "1e308",
                                                    "-1e308",
                                                    "123456789012345678901234567890",
                                                    "-123456789012345678901234567890",
                                                    "18446744073709551616",
                                                    "9223372036854775808",
                                                    "-9223372036854775809",
                                                    "NaN",
                                                    "nan",
                                                    "Infinity",
                                                    "-Infinity",
                                                    "inf",
                                                    "1e-400",
                                                    "4294967296",
                                                    "1000001",
                                                    "-1",
                                                    "2.5",
                                                    "1.0",
                                                    "0.0000001",
                                                    "-0"};
    static const std::vector<std::string> fields = {"block",   "levels",    "seed",
                                                    "azimuth", "elevation", "distance"};
    const std::string field = one_of(fields);
    std::string value = one_of(values);
    // numbers the game accepts are no fuzz: keep the value out of every range
    if (field == "levels" && (value == "1.0" || value == "2.5")) value = "1e999";
    if (field == "seed" && (value == "1.0" || value == "-0" || value == "1000001" ||
                            value == "4294967296" || value == "9223372036854775808"))
      value = "-1";
    if ((field == "azimuth" || field == "elevation") &&
        (value == "-1" || value == "2.5" || value == "1.0" || value == "0.0000001" ||
         value == "-0" || value == "1e-400"))
      value = "NaN";
    if (field == "distance" && (value == "1.0" || value == "2.5")) value = "Infinity";
    if (field == "block" && value == "-0") value = "-1";
    if (pick(4) == 0)
      return {"numbers", field_post("pixel", "[" + value + "," + one_of(values) + "]")};
    if (pick(5) == 0) {  // a coordinate beyond 2 m or not finite
      static const std::vector<std::string> far = {"1e999",    "1e308",     "-1e308", "NaN",
                                                   "Infinity", "2.0000001", "-2.5",   "4294967296"};
      return {"numbers", field_post("target", "[0,0," + one_of(far) + "]")};
    }
    return {"numbers", field_post(field, value)};
  }

  Hostile types() {
    static const std::vector<std::pair<std::string, std::vector<std::string>>> wrong = {
        {"block", {"\"7\"", "[7]", "{}", "true", "null", "7.5", "\"\"", "[]"}},
        {"pixel",
         {"\"1,2\"", "[1]", "[1,2,3]", "[\"a\",\"b\"]", "{}", "[[1],[2]]", "null", "[true,1]"}},
        {"levels", {"\"x\"", "[4]", "true", "null", "{}", "0", "-3", "1000"}},
        {"seed", {"\"1\"", "[1]", "false", "{}", "-5", "null"}},
        {"mode",
         {"7", "\"chess\"", "\"\"", "\"AUTOPLAY\"", "[\"autoplay\"]", "null", "{}",
          "\"one-player \""}},
        {"azimuth", {"\"left\"", "[0]", "true", "{}", "null"}},
        {"distance", {"0", "-1", "100", "\"far\"", "null"}},
        {"target", {"[1,2]", "[1e9,0,0]", "\"x\"", "[0,0,\"z\"]", "{}", "[0,0,0,0]", "null"}}};
    const auto& [field, values] = wrong[pick(wrong.size())];
    if (field == "block" && pick(4) == 0)  // both ways of naming a block at once
      return {"types", post("/api/select", R"({"block":"x","pixel":[1,2]})")};
    return {"types", field_post(field, one_of(values))};
  }

  Hostile traversal() {
    static const std::vector<std::string> paths = {"/../CMakeLists.txt",
                                                   "/../../../../etc/passwd",
                                                   "/%2e%2e/CMakeLists.txt",
                                                   "/%2e%2e/%2e%2e/etc/passwd",
                                                   "/%2E%2E%2F%2E%2E%2FCMakeLists.txt",
                                                   "//etc/passwd",
                                                   "//CMakeLists.txt",
                                                   "/..\\..\\CMakeLists.txt",
                                                   "/%5c..%5cCMakeLists.txt",
                                                   "/\\..\\web\\ui\\app.js",
                                                   "/ui/../../CMakeLists.txt",
                                                   "/app.js/../../CMakeLists.txt",
                                                   "/index.html/..",
                                                   "/web/ui/app.js",
                                                   "/.git/config",
                                                   "/%00",
                                                   "/index.html%00.js",
                                                   "/app.js%00",
                                                   "/api/sessions/..%2f..%2fCMakeLists.txt",
                                                   "/api/sessions/%2e%2e",
                                                   "/api/sessions/../../etc/passwd",
                                                   "/api/sessions/.jsonl",
                                                   "/api/sessions/..jsonl",
                                                   "/api/sessions/a%2f..%2f..%2fetc%2fpasswd.jsonl",
                                                   "/api/sessions/%2e%2e%2f.jsonl",
                                                   "/api/..%2fCMakeLists.txt",
                                                   "/..%252fCMakeLists.txt",
                                                   "/%c0%ae%c0%ae/CMakeLists.txt",
                                                   "/ui/",
                                                   "/web/",
                                                   "/api/state/../../CMakeLists.txt",
                                                   "/.%2e/CMakeLists.txt",
                                                   "/static/../../../CMakeLists.txt",
                                                   "/app.js/",
                                                   "/style.css/.",
                                                   "/./../CMakeLists.txt",
                                                   "/api/sessions//etc/passwd",
                                                   "/api/sessions/C:\\windows\\win.ini",
                                                   "http://127.0.0.1/../CMakeLists.txt"};
    return {"traversal", get(one_of(paths))};
  }

  Hostile get_body() {
    static const std::vector<std::string> targets = {
        "/api/state", "/api/sessions", "/", "/api/openapi.json", "/app.js", "/api/pick?x=1&y=1"};
    const std::string& t = one_of(targets);
    const std::string smuggled = pick(2) ? kSmuggledGame : kSmuggledSelect;
    switch (pick(4)) {
      case 0: {  // the body is a whole second request
        return {"get_body_smuggle",
                get(t, "Content-Length: " + std::to_string(smuggled.size()) + "\r\n") + smuggled};
      }
      case 1: {  // chunked body on GET carrying a request
        char len[16];
        std::snprintf(len, sizeof len, "%zx", smuggled.size());
        return {"get_body_chunked", get(t, "Transfer-Encoding: chunked\r\n") + len + "\r\n" +
                                        smuggled + "\r\n0\r\n\r\n"};
      }
      case 2: {  // a JSON body on GET
        const std::string body = R"({"block":0})";
        return {"get_body_json", get(t, "Content-Type: application/json\r\nContent-Length: " +
                                            std::to_string(body.size()) + "\r\n") +
                                     body};
      }
      default: {  // a length that does not match what follows
        return {"get_body_short",
                get(t, "Content-Length: " + std::to_string(10 + pick(100000)) + "\r\n") + "abc"};
      }
    }
  }

  Hostile framing() {
    const std::string smuggled = pick(2) ? kSmuggledGame : kSmuggledSelect;
    const std::string body = R"({"block":"x"})";
    const std::string head =
        "POST /api/select HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n";
    const std::string cl = "Content-Length: " + std::to_string(body.size()) + "\r\n";
    switch (pick(9)) {
      case 0:  // CL.TE: both framings, a request hidden behind the chunked end
        return {"cl_te", head + cl + "Transfer-Encoding: chunked\r\n\r\n0\r\n\r\n" + smuggled};
      case 1:  // TE.CL
        return {"te_cl", head + "Transfer-Encoding: chunked\r\nContent-Length: 4\r\n\r\n" +
                             "5c\r\n" + smuggled + "\r\n0\r\n\r\n"};
      case 2:  // two different lengths
        return {"two_lengths", head + cl + "Content-Length: 2\r\n\r\n" + body + smuggled};
      case 3: {  // lengths that are not numbers
        static const std::vector<std::string> bad = {
            "-1", "abc", "1e3", "0x10", "12 34", "+13", "99999999999999999999999", "13,13", ""};
        return {"bad_length",
                head + "Content-Length: " + one_of(bad) + "\r\n\r\n" + body + smuggled};
      }
      case 4: {  // codings other than plain chunked
        static const std::vector<std::string> te = {"gzip, chunked", "chunked, identity",
                                                    "xchunked",      "identity",
                                                    "chunked\t",     "ChunKed, chunked"};
        return {"bad_coding",
                head + "Transfer-Encoding: " + one_of(te) + "\r\n\r\n0\r\n\r\n" + smuggled};
      }
      case 5:  // two Transfer-Encoding headers
        return {"two_codings",
                head + "Transfer-Encoding: chunked\r\nTransfer-Encoding: identity\r\n\r\n" +
                    "0\r\n\r\n" + smuggled};
      case 6: {  // broken chunk sizes
        static const std::vector<std::string> chunks = {"zz\r\nabc\r\n0\r\n\r\n",
                                                        "ffffffffffffffff\r\nabc",
                                                        "-5\r\nabc\r\n0\r\n\r\n",
                                                        "3\r\nabcdef\r\n0\r\n\r\n",
                                                        "5",
                                                        "\r\n\r\n"};
        return {"bad_chunks", head + "Transfer-Encoding: chunked\r\n\r\n" + one_of(chunks)};
      }
      case 7:  // a body shorter than its length, then the connection half closes
        return {"short_body", head + "Content-Length: 500\r\n\r\n" + body};
      default:  // a valid chunked body with wrong JSON, then a smuggled request
        return {"chunked_then_more", head + "Transfer-Encoding: chunked\r\n\r\nd\r\n" + body +
                                         "\r\n0\r\n\r\n" + "GARBAGE\r\n\r\n"};
    }
  }

  Hostile oversized() {
    switch (pick(5)) {
      case 0:  // a body past the payload limit, honestly framed
        return {
            "big_body",
            post(post_target(), "{\"a\":\"" + std::string(kMaxPayload + pick(50000), 'x') + "\"}")};
      case 1: {  // the same, chunked
        std::string b =
            "POST /api/select HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n";
        for (int i = 0; i < 12; ++i) b += "400\r\n" + std::string(0x400, ' ') + "\r\n";
        return {"big_chunked", b + "0\r\n\r\n"};
      }
      case 2:  // one huge header
        return {"big_header",
                get("/nope", "X-Big: " + std::string(9000 + pick(60000), 'h') + "\r\n")};
      case 3: {  // very many headers
        std::string h;
        for (size_t i = 0, n = 100 + pick(2000); i < n; ++i)
          h += "X-H" + std::to_string(i) + ": v\r\n";
        return {"many_headers", get("/api/select", h)};
      }
      default:  // a very long target
        return {"long_target",
                get("/api/sessions/" + std::string(3000 + pick(30000), 'a') + ".jsonl")};
    }
  }

  Hostile garbage() {
    static const std::vector<std::string> lines = {
        "GARBAGE\r\n\r\n",
        "GET\r\n\r\n",
        "GET /nope\r\n\r\n",
        "GET /nope HTTP/9.9\r\n\r\n",
        "FOO /api/state HTTP/1.1\r\n\r\n",
        "get /nope http/1.1\r\n\r\n",
        "GET  /nope  HTTP/1.1\r\n\r\n",
        "GET /nope HTTP/1.1\r\nno colon here\r\n\r\n",
        "GET /no\x00pe HTTP/1.1\r\n\r\n",
        "\r\n\r\n",
        "CONNECT 127.0.0.1:22 HTTP/1.1\r\n\r\n",
        "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n",
        "GET /nope HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n",
        "DELETE /api/state HTTP/1.1\r\n\r\n",
        "PUT /api/game HTTP/1.1\r\nContent-Length: 2\r\n\r\n{}",
        "GET /nope HTTP/1.1\r\n: empty\r\n\r\n",
        "GET /nope HTTP/1.1\r\n\tfolded: x\r\n\r\n",
        "TRACE / HTTP/1.1\r\n\r\n",
        "GET /api/select HTTP/1.0\r\n\r\n",
        "\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03"};
    if (pick(3) == 0) {
      std::string noise = random_bytes(1 + pick(3000));
      if (pick(2)) noise += "\r\n\r\n";
      return {"noise", noise};
    }
    return {"garbage", one_of(lines)};
  }

  Hostile queries() {
    static const std::vector<std::string> bad = {
        "abc", "NaN", "nan", "inf", "-inf",    "1e999",  "-5",   "",
        "1,2", "%00", "1e",  "--1", "9999999", "%ff%fe", "1%20", "0x"};
    static const std::vector<std::string> frames = {"/frame.jpg", "/frame.png"};
    switch (pick(4)) {
      case 0:
        return {"query", get("/api/pick?x=" + one_of(bad) + "&y=" + one_of(bad))};
      case 1:
        return {"query", get("/api/pick?y=" + one_of(bad))};  // x missing
      case 2: {
        static const std::vector<std::string> p = {"width", "height", "azimuth", "elevation",
                                                   "distance"};
        return {"query", get(one_of(frames) + "?" + one_of(p) + "=" + one_of(bad))};
      }
      default: {
        std::string q = "/api/pick?";
        for (size_t i = 0, n = 50 + pick(2000); i < n; ++i) q += "x=" + one_of(bad) + "&";
        return {"query", get(q)};
      }
    }
  }

  std::mt19937_64 rng_;
};

// the state without what moves on its own (the real-time factor)
json stable_state(const TestServer& s) {
  auto r = s.client().Get("/api/state");
  if (!r || r->status != 200) return nullptr;
  json j = json::parse(r->body);
  j.erase("real_time_factor");
  return j;
}

TEST(FuzzTest, HostileRequestsGetJsonErrorsAndChangeNothing) {
  RuntimeOptions ro = testing::small_runtime();
  ro.paused = true;
  ServerOptions so;
  so.max_pictures = 2;
  so.max_events = 2;
  so.max_payload = kMaxPayload;
  TestServer server("fuzz_test", ro, so);

  // the smuggled requests would change the state: checked once, on their own
  const json before = stable_state(server);
  ASSERT_FALSE(before.is_null());
  ASSERT_TRUE(before["turn"].is_null());
  ASSERT_TRUE(before["tower"][0]["legal"]) << "block 0 must be legal for the smuggled select";

  Generator gen(kSeed);
  std::map<std::string, int> by_kind, closed_by_kind;
  std::map<int, int> by_status;
  int closed = 0;
  for (int i = 0; i < kRequests; ++i) {
    const Hostile h = gen.next();
    ++by_kind[h.kind];
    const RawAnswer a = testing::raw_exchange(
        server.port(), h.bytes, h.keep_open ? kSilence : std::chrono::milliseconds(8000),
        !h.keep_open);
    SCOPED_TRACE("request " + std::to_string(i) + " (" + h.kind + "): " +
                 json(h.bytes.substr(0, 160)).dump(-1, ' ', true, json::error_handler_t::replace));
    ASSERT_TRUE(a.connected) << "the server is down";
    // a refused framing ends the connection at once: no waiting for more
    ASSERT_FALSE(a.timed_out) << "no close after " << a.bytes.substr(0, 300);
    ASSERT_TRUE(a.after.empty()) << "something behind a refused request was answered:\n"
                                 << a.bytes.substr(0, 600);
    if (a.status == 0) {
      // HTTP itself broken: the server closed without an answer
      EXPECT_TRUE(a.bytes.empty()) << a.bytes.substr(0, 200);
      ++closed;
      ++closed_by_kind[h.kind];
      continue;
    }
    ++by_status[a.status];
    EXPECT_GE(a.status, 400) << a.head;
    EXPECT_LT(a.status, 500) << a.head << "\n" << a.body.substr(0, 300);
    std::string head = a.head;
    for (char& c : head) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    EXPECT_NE(head.find("content-type: application/json"), std::string::npos) << a.head;
    const json body = json::parse(a.body, nullptr, false);
    ASSERT_TRUE(body.is_object() && body.contains("error")) << a.head << "\n"
                                                            << a.body.substr(0, 300);
    EXPECT_TRUE(body["error"]["code"].is_string());
    EXPECT_TRUE(body["error"]["message"].is_string());
    if (i % 200 == 199) {
      ASSERT_EQ(stable_state(server), before) << "state changed by request <= " << i;
    }
  }
  EXPECT_EQ(stable_state(server), before);

  // what was sent and how it was answered, for the report
  std::string summary = "kinds:";
  for (const auto& [k, n] : by_kind) summary += " " + k + "=" + std::to_string(n);
  summary += "\nstatuses:";
  for (const auto& [s, n] : by_status) summary += " " + std::to_string(s) + "=" + std::to_string(n);
  summary += "\nclosed without an answer: " + std::to_string(closed) + " (";
  for (const auto& [k, n] : closed_by_kind) summary += " " + k + "=" + std::to_string(n);
  std::cout << summary << " )\n";
  RecordProperty("closed_without_answer", closed);
  // most hostile requests are answered in words, not just dropped
  EXPECT_LT(closed, kRequests / 4);

  // and the server still does its job: the smuggled select itself is accepted
  auto ok = server.client().Post("/api/select", R"({"block":0})", "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 202);
}

}  // namespace
}  // namespace jenga::web
