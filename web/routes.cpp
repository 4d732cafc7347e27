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

void Router::del(const std::string& path, json operation, Handler handler) {
  add("delete", path, std::move(operation));
  http_.Delete(path_regex(path), std::move(handler));
}

namespace {

constexpr const char* kRoomPrefix = "/rooms/{room}";

}  // namespace

std::pair<Handler, Handler> Router::room_handlers(const std::string& method, const std::string& path,
                                                  json operation, RoomHandler handler) {
  json in_room = operation;
  json& params = in_room["parameters"];
  if (params.is_null()) params = json::array();
  params.insert(params.begin(), json{{"name", "room"},
                                     {"in", "path"},
                                     {"required", true},
                                     {"description", "the room's id (GET /api/rooms); \"main\" is the default room"},
                                     {"schema", {{"type", "string"}, {"pattern", "^[a-z0-9][a-z0-9-]{0,39}$"}}}});
  if (!in_room["responses"].contains("404"))
    in_room["responses"]["404"] = error_response("no such room (unknown_room)");
  in_room["responses"]["400"] = error_response("malformed request, or a room id that is not an id (bad_room_id)");
  add(method, path, std::move(operation));
  add(method, std::string(kRoomPrefix) + path, std::move(in_room));
  const auto own = std::make_shared<std::regex>(path_regex(path));
  const bool has_params = !path_params(path).empty();
  Handler main_room = [this, handler](const httplib::Request& req, httplib::Response& res) {
    const auto room = finder_("main", res);
    if (room) handler(room, req, res);
  };
  Handler any_room = [this, handler, own, has_params](const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.matches[1];
    const auto room = finder_(id, res);
    if (!room) return;
    if (!has_params) return handler(room, req, res);
    // the route's own parameters where its handler reads them: [1], [2], ...
    httplib::Request own_req = req;
    own_req.path = req.path.substr(std::string("/rooms/").size() + id.size());
    if (!std::regex_match(own_req.path, own_req.matches, *own)) return;
    handler(room, own_req, res);
  };
  return {main_room, any_room};
}

void Router::room_get(const std::string& path, json operation, RoomHandler handler) {
  auto [main_room, any_room] = room_handlers("get", path, std::move(operation), std::move(handler));
  http_.Get(path_regex(path), std::move(main_room));
  http_.Get(path_regex(std::string(kRoomPrefix) + path), std::move(any_room));
}

void Router::room_post(const std::string& path, json operation, RoomHandler handler) {
  auto [main_room, any_room] = room_handlers("post", path, std::move(operation), std::move(handler));
  http_.Post(path_regex(path), std::move(main_room));
  http_.Post(path_regex(std::string(kRoomPrefix) + path), std::move(any_room));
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
