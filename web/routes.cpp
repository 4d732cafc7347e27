#include "web/routes.h"

#include <httplib.h>

#include <regex>
#include <stdexcept>

namespace jenga::web {

using nlohmann::json;

namespace {

// "{name}" segments of a template, in order
std::vector<std::string> path_params(const std::string& path) {
  std::vector<std::string> names;
  static const std::regex param(R"(\{([A-Za-z_][A-Za-z0-9_]*)\})");
  for (auto it = std::sregex_iterator(path.begin(), path.end(), param);
       it != std::sregex_iterator(); ++it)
    names.push_back((*it)[1]);
  return names;
}

}  // namespace

std::string path_regex(const std::string& path) {
  std::string out;
  for (size_t i = 0; i < path.size(); ++i) {
    const char c = path[i];
    if (c == '{') {
      const size_t end = path.find('}', i);
      if (end == std::string::npos) throw std::invalid_argument("route " + path + ": unclosed '{'");
      out += "([^/]+)";
      i = end;
    } else if (std::string_view(".+*?^$()[]|\\").find(c) != std::string_view::npos) {
      out += '\\';
      out += c;
    } else {
      out += c;
    }
  }
  return out;
}

void Router::get(const std::string& path, json operation, Handler handler) {
  add("get", path, std::move(operation));
  http_.Get(path_regex(path), std::move(handler));
}

void Router::post(const std::string& path, json operation, Handler handler) {
  add("post", path, std::move(operation));
  http_.Post(path_regex(path), std::move(handler));
}

void Router::add(const std::string& method, const std::string& path, json operation) {
  for (const Route& r : routes_)
    if (r.method == method && r.path == path)
      throw std::invalid_argument("route registered twice: " + path);
  if (!operation.contains("summary"))
    throw std::invalid_argument("route " + path + ": operation has no summary");
  if (!operation.contains("responses"))
    throw std::invalid_argument("route " + path + ": operation has no responses");
  json& params = operation["parameters"];
  if (params.is_null()) params = json::array();
  for (const std::string& name : path_params(path)) {
    bool listed = false;
    for (const auto& p : params)
      listed = listed || (p.value("in", "") == "path" && p.value("name", "") == name);
    if (!listed)
      params.push_back(
          {{"name", name}, {"in", "path"}, {"required", true}, {"schema", {{"type", "string"}}}});
  }
  if (params.empty()) operation.erase("parameters");
  routes_.push_back({method, path, std::move(operation)});
}

json Router::openapi() const {
  json paths = json::object();
  for (const Route& r : routes_) paths[r.path][r.method] = r.operation;
  return {
      {"openapi", "3.0.3"},
      {"info",
       {{"title", "Jenga with two UR3 arms"},
        {"version", "1"},
        {"description",
         "The simulator's HTTP API: game state, selecting blocks, inverse kinematics, planning, "
         "the live "
         "picture and recorded sessions. Every error is {\"error\": {\"code\", \"message\"}} with "
         "a 4xx or 5xx "
         "status. Units are SI (m, rad, s, N)."}}},
      {"paths", paths},
      {"components",
       {{"schemas",
         {{"Error",
           {{"type", "object"},
            {"required", {"error"}},
            {"properties",
             {{"error",
               {{"type", "object"},
                {"required", {"code", "message"}},
                {"properties",
                 {{"code", {{"type", "string"}}}, {"message", {{"type", "string"}}}}}}}}}}},
          {"Vector3",
           {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 3}, {"maxItems", 3}}},
          {"Joints",
           {{"type", "array"},
            {"items", {{"type", "number"}}},
            {"minItems", 6},
            {"maxItems", 6}}}}}}}};
}

json json_response(const std::string& description, json schema) {
  return {{"description", description},
          {"content", {{"application/json", {{"schema", std::move(schema)}}}}}};
}

json error_response(const std::string& description) {
  return {
      {"description", description},
      {"content", {{"application/json", {{"schema", {{"$ref", "#/components/schemas/Error"}}}}}}}};
}

json json_body(json schema, bool required) {
  return {{"required", required},
          {"content", {{"application/json", {{"schema", std::move(schema)}}}}}};
}

json query_param(const std::string& name, const std::string& description, json schema,
                 bool required) {
  return {{"name", name},
          {"in", "query"},
          {"required", required},
          {"description", description},
          {"schema", std::move(schema)}};
}

}  // namespace jenga::web
