// Request validation and JSON answers for the handlers: check inputs at the
// boundary, once (STYLE.md), and name what was wrong. Every error is
// {"error": {"code": ..., "message": ...}} with a 4xx status.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

#include "engine/render/camera.h"
#include "game/game_snapshot.h"

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace jenga::web {

// nesting deeper than this is refused before it is built (hostile bodies)
constexpr int kMaxJsonDepth = 16;

void set_json(httplib::Response& res, int status, const nlohmann::json& body);
void set_error(httplib::Response& res, int status, const std::string& code,
               const std::string& message);

// a command the sim thread refused, as the 4xx of its code (web/codec.h
// refusal_status; shutting_down is a 503 with Retry-After)
void set_refusal(httplib::Response& res, const game::CommandRefusal& refusal);
// a command the sim thread did not take in time (dropped, nothing changed): 503 sim_busy, Retry-After
void set_not_taken(httplib::Response& res);

// the body as a JSON object; answers 400 and returns false otherwise
bool parse_body(const httplib::Request& req, httplib::Response& res, nlohmann::json& out);
// parses text as a JSON object within kMaxJsonDepth; the error names why
std::optional<nlohmann::json> parse_object(const std::string& text, std::string& error);

std::optional<uint32_t> read_block_id(const nlohmann::json& body, const char* field,
                                      httplib::Response& res);
std::optional<Eigen::Vector2d> read_pixel(const nlohmann::json& body, const char* field, int width,
                                          int height, httplib::Response& res);
std::optional<long long> read_int(const nlohmann::json& body, const char* field, long long lo,
                                  long long hi, httplib::Response& res);
std::optional<double> read_query_number(const httplib::Request& req, const char* name, double lo,
                                        double hi, httplib::Response& res);

nlohmann::json view_json(const OrbitView& v);
// azimuth, elevation, distance, target from a JSON body into v; 400/422 naming the field
bool read_view(const nlohmann::json& body, OrbitView& v, httplib::Response& res);
// the same from query parameters azimuth, elevation, distance
bool read_view_query(const httplib::Request& req, OrbitView& v, httplib::Response& res);

// answers with the file at `path`, streamed from disk in 64 KiB pieces (never
// read whole into memory), offered for download as `download_name`; false
// (and nothing set) when the file cannot be opened
bool send_file(httplib::Response& res, const std::string& path, const std::string& mime,
               const std::string& download_name);

// the recordings in `dir`, newest first; `live` marks the one being written
nlohmann::json list_sessions(const std::string& dir, const std::set<std::string>& live);
// the file of session `id` in `dir`, if the id is well-formed and exists
std::optional<std::string> session_path(const std::string& dir, const std::string& id);

}  // namespace jenga::web
