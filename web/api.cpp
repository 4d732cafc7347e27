#include "web/api.h"

#include "web/codec.h"

#include <httplib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>

namespace jenga::web {

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

const std::regex kSessionId("[A-Za-z0-9][A-Za-z0-9._-]{0,127}\\.jsonl");
}  // namespace

void set_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void set_error(httplib::Response& res, int status, const std::string& code,
               const std::string& message) {
  // error_handler_t::replace: a message with invalid UTF-8 (echoed input) still serialises
  res.status = status;
  res.set_content(json({{"error", {{"code", code}, {"message", message}}}})
                      .dump(-1, ' ', false, json::error_handler_t::replace),
                  "application/json");
}

std::optional<json> parse_object(const std::string& text, std::string& error) {
  bool too_deep = false;
  json j;
  try {
    j = json::parse(text, [&](int depth, json::parse_event_t, json&) {
      if (depth > kMaxJsonDepth) too_deep = true;
      return !too_deep;
    });
  } catch (const json::out_of_range& e) {
    // a number JSON allows but a double cannot hold (1e999)
    error = std::string("body has a number out of range: ") + e.what();
    return std::nullopt;
  } catch (const json::exception& e) {
    error = too_deep ? "body nests deeper than " + std::to_string(kMaxJsonDepth) + " levels"
                     : std::string("body is not valid JSON: ") + e.what();
    return std::nullopt;
  }
  if (too_deep) {
    error = "body nests deeper than " + std::to_string(kMaxJsonDepth) + " levels";
    return std::nullopt;
  }
  if (!j.is_object()) {
    error = "body must be a JSON object";
    return std::nullopt;
  }
  return j;
}

void set_refusal(httplib::Response& res, const game::CommandRefusal& r) {
  if (r.code == "shutting_down") {
    res.set_header("Retry-After", "5");
    return set_error(res, 503, r.code, r.message);
  }
  set_error(res, refusal_status(r.code), r.code, r.message);
}

void set_not_taken(httplib::Response& res) {
  res.set_header("Retry-After", "1");
  set_error(res, 503, "sim_busy", "the simulation did not take the command in time; nothing was changed; try again");
}

bool parse_body(const httplib::Request& req, httplib::Response& res, json& out) {
  std::string error;
  auto j = parse_object(req.body, error);
  if (!j) {
    set_error(res, 400, "bad_json", error);
    return false;
  }
  out = std::move(*j);
  return true;
}

std::optional<uint32_t> read_block_id(const json& body, const char* field, httplib::Response& res) {
  const json& v = body[field];
  if (!v.is_number_integer() && !v.is_number_unsigned()) {
    set_error(res, 400, "bad_request",
              std::string(field) + ": expected a block id (a non-negative integer)");
    return std::nullopt;
  }
  if (v.is_number_integer() && v.get<long long>() < 0) {
    set_error(res, 404, "unknown_block", std::string(field) + ": no block " + v.dump());
    return std::nullopt;
  }
  const unsigned long long id = v.get<unsigned long long>();
  if (id > 1000000) {
    set_error(res, 404, "unknown_block", std::string(field) + ": no block " + std::to_string(id));
    return std::nullopt;
  }
  return static_cast<uint32_t>(id);
}

std::optional<Eigen::Vector2d> read_pixel(const json& body, const char* field, int width,
                                          int height, httplib::Response& res) {
  const json& v = body[field];
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    set_error(res, 400, "bad_request", std::string(field) + ": expected [x, y] in pixels");
    return std::nullopt;
  }
  const double x = v[0].get<double>(), y = v[1].get<double>();
  if (!std::isfinite(x) || !std::isfinite(y) || x < 0 || y < 0 || x >= width || y >= height) {
    set_error(res, 422, "off_image",
              std::string(field) + ": outside the " + std::to_string(width) + "x" +
                  std::to_string(height) + " view");
    return std::nullopt;
  }
  return Eigen::Vector2d(x, y);
}

std::optional<long long> read_int(const json& body, const char* field, long long lo, long long hi,
                                  httplib::Response& res) {
  const json& v = body[field];
  if (!v.is_number_integer() && !v.is_number_unsigned()) {
    set_error(res, 400, "bad_request", std::string(field) + ": expected an integer");
    return std::nullopt;
  }
  if (v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(hi)) {
    set_error(res, 422, "out_of_range",
              std::string(field) + ": must be at most " + std::to_string(hi));
    return std::nullopt;
  }
  const long long x = v.get<long long>();
  if (x < lo || x > hi) {
    set_error(
        res, 422, "out_of_range",
        std::string(field) + ": must be in " + std::to_string(lo) + ".." + std::to_string(hi));
    return std::nullopt;
  }
  return x;
}

std::optional<double> read_query_number(const httplib::Request& req, const char* name, double lo,
                                        double hi, httplib::Response& res) {
  if (!req.has_param(name)) {
    set_error(res, 400, "bad_request", std::string("missing query parameter ") + name);
    return std::nullopt;
  }
  const std::string s = req.get_param_value(name);
  double v = 0;
  size_t used = 0;
  try {
    v = std::stod(s, &used);
  } catch (...) {
    used = 0;
  }
  if (used == 0 || used != s.size() || !std::isfinite(v)) {
    set_error(res, 400, "bad_request", std::string(name) + ": expected a number");
    return std::nullopt;
  }
  if (v < lo || v > hi) {
    set_error(res, 422, "out_of_range",
              std::string(name) + ": must be in " + std::to_string(lo) + ".." + std::to_string(hi));
    return std::nullopt;
  }
  return v;
}

json view_json(const OrbitView& v) {
  return {{"azimuth", v.azimuth},
          {"elevation", v.elevation},
          {"distance", v.distance},
          {"target", {v.target_W.x(), v.target_W.y(), v.target_W.z()}}};
}

namespace {
bool read_number(const json& body, const char* field, double lo, double hi, double& out,
                 httplib::Response& res) {
  if (!body.contains(field)) return true;
  const json& v = body[field];
  if (!v.is_number()) {
    set_error(res, 400, "bad_request", std::string(field) + ": expected a number");
    return false;
  }
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) {
    set_error(
        res, 422, "out_of_range",
        std::string(field) + ": must be in " + std::to_string(lo) + ".." + std::to_string(hi));
    return false;
  }
  out = x;
  return true;
}
}  // namespace

bool read_view(const json& body, OrbitView& v, httplib::Response& res) {
  constexpr double kPi = 3.141592653589793;
  if (!read_number(body, "azimuth", -4 * kPi, 4 * kPi, v.azimuth, res)) return false;
  if (!read_number(body, "elevation", -1.5, 1.5, v.elevation, res)) return false;
  if (!read_number(body, "distance", 0.2, 5.0, v.distance, res)) return false;
  if (body.contains("target")) {
    const json& t = body["target"];
    if (!t.is_array() || t.size() != 3 || !t[0].is_number() || !t[1].is_number() ||
        !t[2].is_number()) {
      set_error(res, 400, "bad_request", "target: expected [x, y, z] in metres");
      return false;
    }
    const Eigen::Vector3d p(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 2.0) {
      set_error(res, 422, "out_of_range", "target: each coordinate must be finite and within 2 m");
      return false;
    }
    v.target_W = p;
  }
  return true;
}

bool read_view_query(const httplib::Request& req, OrbitView& v, httplib::Response& res) {
  constexpr double kPi = 3.141592653589793;
  struct Field {
    const char* name;
    double lo, hi;
    double* out;
  } fields[] = {{"azimuth", -4 * kPi, 4 * kPi, &v.azimuth},
                {"elevation", -1.5, 1.5, &v.elevation},
                {"distance", 0.2, 5.0, &v.distance}};
  for (const Field& f : fields) {
    if (!req.has_param(f.name)) continue;
    const auto x = read_query_number(req, f.name, f.lo, f.hi, res);
    if (!x) return false;
    *f.out = *x;
  }
  return true;
}

json list_sessions(const std::string& dir, const std::set<std::string>& live) {
  std::vector<fs::directory_entry> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && std::regex_match(name, kSessionId)) files.push_back(e);
  }
  std::sort(files.begin(), files.end(),
            [](const auto& a, const auto& b) { return a.last_write_time() > b.last_write_time(); });
  json out = json::array();
  for (const auto& f : files) {
    const std::string name = f.path().filename().string();
    const bool is_live = live.count(name) > 0;
    json entry = {{"id", name}, {"bytes", f.file_size()}, {"live", is_live}};
    // what the file says of itself, from its first line and its last bytes
    // (a listing reads no whole session): format, build, and whether it
    // ended cleanly or was cut (the server died while it recorded)
    std::ifstream in(f.path(), std::ios::binary);
    std::string first;
    std::getline(in, first);
    if (auto header = json::parse(first, nullptr, false); header.is_object()) {
      entry["format"] = header.value("format", 0);
      entry["recorded_by"] = header.value("build", "");
      entry["mode"] = header.value("mode", "");
      entry["motion"] = header.contains("motion");
    }
    std::string tail(256, '\0');
    in.clear();
    in.seekg(0, std::ios::end);
    const auto size = static_cast<std::streamoff>(in.tellg());
    in.seekg(std::max<std::streamoff>(0, size - 256));
    in.read(tail.data(), 256);
    tail.resize(static_cast<size_t>(in.gcount()));
    const bool ended = tail.find("\"type\":\"end\"") != std::string::npos;
    entry["state"] = is_live ? "live" : ended ? "complete" : "cut";
    out.push_back(entry);
  }
  return out;
}

std::optional<std::string> session_path(const std::string& dir, const std::string& id) {
  if (!std::regex_match(id, kSessionId)) return std::nullopt;
  const fs::path p = fs::path(dir) / id;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  return p.string();
}

bool send_file(httplib::Response& res, const std::string& path, const std::string& mime,
               const std::string& download_name) {
  auto in = std::make_shared<std::ifstream>(path, std::ios::binary);
  if (!*in) return false;
  res.set_header("Content-Disposition", "attachment; filename=\"" + download_name + "\"");
  res.set_chunked_content_provider(mime, [in](size_t, httplib::DataSink& sink) {
    try {
      char buf[65536];
      in->read(buf, sizeof buf);
      const std::streamsize n = in->gcount();
      if (n > 0 && !sink.write(buf, static_cast<size_t>(n))) return false;
      if (!*in) sink.done();
      return true;
    } catch (...) {
      return false;  // a provider must not throw: httplib would end the process
    }
  });
  return true;
}

}  // namespace jenga::web
