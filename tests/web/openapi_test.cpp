// The OpenAPI document is true: it is shaped as OpenAPI 3 asks, and every
// route it describes answers through its handler with a status it documents.
// It walks the Router's table, so routes other files register are covered.
#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "tests/web/test_server.h"
#include "web/routes.h"

namespace jenga::web {
namespace {

using nlohmann::json;
using testing::TestServer;

const std::set<std::string> kMethods = {"get",     "put",  "post",  "delete",
                                        "options", "head", "patch", "trace"};

class OpenApiTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ServerOptions so;
    so.max_pictures = 4;
    so.max_events = 4;
    server_ = new TestServer("openapi_test", testing::small_runtime(), so);
  }
  static void TearDownTestSuite() { delete server_; }
  static inline TestServer* server_ = nullptr;
};

// every {"$ref": ...} anywhere under j
void collect_refs(const json& j, std::vector<std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key() == "$ref" && it->is_string()) out.push_back(*it);
      collect_refs(*it, out);
    }
  } else if (j.is_array()) {
    for (const auto& e : j) collect_refs(e, out);
  }
}

std::vector<std::string> template_params(const std::string& path) {
  std::vector<std::string> names;
  static const std::regex param(R"(\{([^}/]+)\})");
  for (auto it = std::sregex_iterator(path.begin(), path.end(), param);
       it != std::sregex_iterator(); ++it)
    names.push_back((*it)[1]);
  return names;
}

TEST_F(OpenApiTest, ServedDocumentIsTheRoutersTable) {
  auto r = server_->client().Get("/api/openapi.json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  EXPECT_EQ(json::parse(r->body), server_->server->router().openapi());
}

TEST_F(OpenApiTest, DocumentIsShapedAsOpenApi3) {
  const json doc = server_->server->router().openapi();
  ASSERT_TRUE(doc["openapi"].is_string());
  EXPECT_EQ(doc["openapi"].get<std::string>().rfind("3.", 0), 0u);
  EXPECT_TRUE(doc["info"]["title"].is_string());
  EXPECT_TRUE(doc["info"]["version"].is_string());
  ASSERT_TRUE(doc["paths"].is_object());
  ASSERT_FALSE(doc["paths"].empty());
  std::set<std::string> operation_ids;
  size_t operations = 0;
  for (auto path = doc["paths"].begin(); path != doc["paths"].end(); ++path) {
    const std::string p = path.key();
    SCOPED_TRACE(p);
    EXPECT_EQ(p.rfind('/', 0), 0u) << "a path starts with /";
    ASSERT_TRUE(path->is_object());
    EXPECT_FALSE(path->empty()) << "a path has operations";
    const auto in_template = template_params(p);
    for (auto op = path->begin(); op != path->end(); ++op) {
      SCOPED_TRACE(op.key());
      ++operations;
      EXPECT_TRUE(kMethods.count(op.key())) << "not an HTTP method: " << op.key();
      ASSERT_TRUE((*op)["summary"].is_string());
      EXPECT_FALSE((*op)["summary"].get<std::string>().empty());
      if (op->contains("operationId")) {
        EXPECT_TRUE(operation_ids.insert((*op)["operationId"]).second);
      }
      // responses: status codes (or "default"), each with a description
      const json& responses = (*op)["responses"];
      ASSERT_TRUE(responses.is_object());
      EXPECT_FALSE(responses.empty());
      for (auto resp = responses.begin(); resp != responses.end(); ++resp) {
        EXPECT_TRUE(resp.key() == "default" ||
                    std::regex_match(resp.key(), std::regex("[1-5][0-9][0-9]")))
            << resp.key();
        EXPECT_TRUE((*resp)["description"].is_string()) << resp.key();
        if (resp->contains("content")) {
          EXPECT_TRUE((*resp)["content"].is_object());
        }
      }
      // parameters: named, placed, typed; every template segment declared as a required path
      // parameter
      std::set<std::string> declared_path;
      if (op->contains("parameters")) {
        ASSERT_TRUE((*op)["parameters"].is_array());
        std::set<std::pair<std::string, std::string>> seen;
        for (const json& prm : (*op)["parameters"]) {
          ASSERT_TRUE(prm["name"].is_string());
          ASSERT_TRUE(prm["in"].is_string());
          const std::string in = prm["in"];
          EXPECT_TRUE(in == "query" || in == "path" || in == "header" || in == "cookie") << in;
          EXPECT_TRUE(prm.contains("schema") || prm.contains("content")) << prm["name"];
          EXPECT_TRUE(seen.insert({prm["name"], in}).second) << "parameter twice: " << prm["name"];
          if (in == "path") {
            declared_path.insert(prm["name"]);
            EXPECT_EQ(prm.value("required", false), true) << "a path parameter is required";
          }
        }
      }
      EXPECT_EQ(declared_path, std::set<std::string>(in_template.begin(), in_template.end()));
      if (op->contains("requestBody")) {
        ASSERT_TRUE((*op)["requestBody"]["content"].is_object());
        EXPECT_FALSE((*op)["requestBody"]["content"].empty());
      }
    }
  }
  EXPECT_EQ(operations, server_->server->router().routes().size());
}

TEST_F(OpenApiTest, EveryRefResolves) {
  const json doc = server_->server->router().openapi();
  std::vector<std::string> refs;
  collect_refs(doc, refs);
  EXPECT_FALSE(refs.empty());  // the Error schema at least
  for (const std::string& ref : refs) {
    ASSERT_EQ(ref.rfind("#/", 0), 0u) << "only local refs: " << ref;
    const json::json_pointer ptr(ref.substr(1));
    EXPECT_TRUE(doc.contains(ptr)) << "dangling $ref " << ref;
  }
}

// a value the parameter's schema accepts, written as a query string value
std::string sample_value(const json& schema) {
  if (schema.contains("enum") && !schema["enum"].empty()) {
    const json& e = schema["enum"][0];
    return e.is_string() ? e.get<std::string>() : e.dump();
  }
  const std::string type = schema.value("type", "string");
  if (type == "integer" || type == "number") {
    const double lo = schema.value("minimum", 1.0);
    return std::to_string(static_cast<long long>(lo < 1 ? 1 : lo));
  }
  if (type == "boolean") return "true";
  return "x";
}

// is `content_type` one of the documented response's media types
bool is_streaming(const json& responses) {
  const json ok = responses.value("200", json::object());
  if (!ok.contains("content")) return false;
  for (auto it = ok["content"].begin(); it != ok["content"].end(); ++it)
    if (it.key().rfind("multipart/", 0) == 0 || it.key() == "text/event-stream") return true;
  return false;
}

TEST_F(OpenApiTest, EveryDescribedRouteAnswersWithADocumentedStatus) {
  const json doc = server_->server->router().openapi();
  int checked = 0;
  for (const Route& route : server_->server->router().routes()) {
    const json& op = route.operation;
    // path parameters "x", required query parameters from their schema
    std::string path = std::regex_replace(route.path, std::regex(R"(\{[^}/]+\})"), "x");
    std::string query;
    for (const json& prm : op.value("parameters", json::array()))
      if (prm["in"] == "query" && prm.value("required", false))
        query += (query.empty() ? "?" : "&") + prm["name"].get<std::string>() + "=" +
                 sample_value(prm.value("schema", json::object()));
    SCOPED_TRACE(route.method + " " + path + query);
    httplib::Request req;
    req.method = route.method == "get" ? "GET" : route.method == "post" ? "POST" : route.method;
    req.path = path + query;
    if (req.method == "POST") {
      req.body = "{}";
      req.set_header("Content-Type", "application/json");
    }
    // a stream answers its head and is then left (the handler keeps writing)
    const bool stream = is_streaming(op["responses"]);
    req.response_handler = [stream](const httplib::Response& r) {
      return !(stream && r.status == 200);
    };
    std::string received;  // a content receiver takes the body away from res.body
    req.content_receiver = [&received](const char* data, size_t n, uint64_t, uint64_t) {
      received.append(data, n);
      return true;
    };
    httplib::Client c = server_->client();
    httplib::Response res;
    httplib::Error err = httplib::Error::Success;
    const bool done = c.send(req, res, err);
    if (!done) {
      ASSERT_TRUE(stream && err == httplib::Error::Canceled) << httplib::to_string(err);
    }
    ASSERT_NE(res.status, -1) << "no answer";
    res.body = received;
    const std::string status = std::to_string(res.status);
    ASSERT_TRUE(op["responses"].contains(status) || op["responses"].contains("default"))
        << "status " << status << " is not documented; body: " << res.body.substr(0, 200);
    if (res.status >= 400) {
      // answered by the route: not the generic 404 of a path nobody serves
      const json body = json::parse(res.body, nullptr, false);
      ASSERT_TRUE(body.is_object() && body.contains("error")) << res.body.substr(0, 200);
      if (res.status == 404) {
        EXPECT_NE(body["error"]["code"], "not_found") << "route not served: " << path;
      }
      const json documented =
          op["responses"].value(status, op["responses"].value("default", json::object()));
      if (documented.contains("content") && documented["content"].contains("application/json")) {
        EXPECT_EQ(res.get_header_value("Content-Type"), "application/json");
        EXPECT_TRUE(body["error"]["code"].is_string());
        EXPECT_TRUE(body["error"]["message"].is_string());
      }
    }
    ++checked;
  }
  std::cout << checked << " described routes answered through their handlers\n";
  EXPECT_EQ(checked, static_cast<int>(server_->server->router().routes().size()));
  EXPECT_GE(checked, 11);  // the routes server.cpp registers itself
}

// no handler hides outside the table: a described path asked with a method
// the table does not list is not served, and paths near the API are unknown
TEST_F(OpenApiTest, NothingIsServedOutsideTheTable) {
  std::map<std::string, std::set<std::string>> methods;  // concrete path -> methods in the table
  for (const Route& route : server_->server->router().routes())
    methods[std::regex_replace(route.path, std::regex(R"(\{[^}/]+\})"), "x")].insert(route.method);
  httplib::Client c = server_->client();
  int asked = 0;
  for (const auto& [path, listed] : methods) {
    for (const std::string m : {"get", "post", "put", "delete", "patch"}) {
      if (listed.count(m)) continue;
      SCOPED_TRACE(m + " " + path);
      httplib::Request req;
      for (char ch : m)
        req.method += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      req.path = path;
      if (m != "get") {
        req.body = "{}";
        req.set_header("Content-Type", "application/json");
      }
      httplib::Response res;
      httplib::Error err;
      ASSERT_TRUE(c.send(req, res, err)) << httplib::to_string(err);
      EXPECT_TRUE(res.status == 404 || res.status == 405) << res.status;
      const json body = json::parse(res.body, nullptr, false);
      ASSERT_TRUE(body.is_object() && body.contains("error")) << res.body.substr(0, 200);
      EXPECT_TRUE(body["error"]["code"] == "not_found" ||
                  body["error"]["code"] == "method_not_allowed");
      ++asked;
    }
  }
  EXPECT_GT(asked, 0);
  for (const char* path :
       {"/api", "/api/", "/api/state/", "/api/state/x", "/api/sessions/x/y", "/api/nope"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
    const json body = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(body.is_object()) << path;
    EXPECT_EQ(body["error"]["code"], "not_found") << path;
  }
}

}  // namespace
}  // namespace jenga::web
