// The route table: every API route is registered here once, with its
// OpenAPI 3 operation beside its handler, so /api/openapi.json is made from
// the same table that answers requests and cannot forget a route.
//
// Paths are written as OpenAPI templates ("/api/sessions/{id}"); a "{name}"
// segment matches one path segment and reaches the handler as
// req.matches[1], [2], ... in order. The rest of the path is literal.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace jenga::web {

class GameRuntime;

using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;
// a route of a room (web/rooms.h): the handler gets the room's runtime, held
// for as long as the handler runs (a stream's provider keeps its own copy)
using RoomHandler =
    std::function<void(const std::shared_ptr<GameRuntime>&, const httplib::Request&, httplib::Response&)>;
// the room of an id, or nullptr after writing the refusal (400 not an id, 404 unknown)
using RoomFinder = std::function<std::shared_ptr<GameRuntime>(const std::string& id, httplib::Response&)>;

struct Route {
  std::string method;        // "get", "post", "delete" (OpenAPI's lower case)
  std::string path;          // the OpenAPI template
  nlohmann::json operation;  // the OpenAPI operation object
};

class Router {
 public:
  explicit Router(httplib::Server& http) : http_(http) {}

  // `operation` is an OpenAPI operation object (summary, parameters,
  // requestBody, responses); path parameters are added from the template
  // when it does not list them
  void get(const std::string& path, nlohmann::json operation, Handler handler);
  void post(const std::string& path, nlohmann::json operation, Handler handler);
  void del(const std::string& path, nlohmann::json operation, Handler handler);

  // a route of every room: `path` answers for the default room, and
  // "/rooms/{room}" + path for room `room`. In the handler req.matches holds
  // `path`'s own parameters at [1], [2], ... in both cases
  void room_get(const std::string& path, nlohmann::json operation, RoomHandler handler);
  void room_post(const std::string& path, nlohmann::json operation, RoomHandler handler);
  // how room routes find their room (before the first request)
  void set_rooms(RoomFinder finder) { finder_ = std::move(finder); }

  const std::vector<Route>& routes() const { return routes_; }
  // the whole OpenAPI 3 document of the routes registered so far
  nlohmann::json openapi() const;

 private:
  void add(const std::string& method, const std::string& path, nlohmann::json operation);
  // the two handlers of a room route (default room, /rooms/{room})
  std::pair<Handler, Handler> room_handlers(const std::string& method, const std::string& path,
                                            nlohmann::json operation, RoomHandler handler);

  httplib::Server& http_;
  RoomFinder finder_;
  std::vector<Route> routes_;
};

// the regex httplib matches for an OpenAPI path template (exposed for tests)
std::string path_regex(const std::string& path_template);

// OpenAPI fragments used by many routes
nlohmann::json json_response(const std::string& description,
                             nlohmann::json schema = {{"type", "object"}});
nlohmann::json error_response(const std::string& description);  // refers to the Error schema
nlohmann::json json_body(nlohmann::json schema, bool required = true);
nlohmann::json query_param(const std::string& name, const std::string& description,
                           nlohmann::json schema, bool required = false);

}  // namespace jenga::web
