#include "glassnav/planning/waypoints_io.hpp"

#include "glassnav/error.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace glassnav {

namespace {

using nlohmann::json;

std::string brief(const json& j) {
  std::string s = j.dump();
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

double number(const json& j, const std::string& source, const std::string& path) {
  if (!j.is_number())
    fail(source, ": ", path, ": expected a number (got ", j.type_name(), " ", brief(j), ")");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(source, ": ", path, ": expected a finite number (got ", v, ")");
  return v;
}

Eigen::Vector3d vector3(const json& j, const std::string& source, const std::string& path) {
  if (!j.is_array() || j.size() != 3)
    fail(source, ": ", path, ": expected an array of 3 numbers (got ", brief(j), ")");
  Eigen::Vector3d v;
  for (int a = 0; a < 3; ++a) v(a) = number(j[a], source, path + "/" + std::to_string(a));
  return v;
}

std::string lineColumn(const std::string& text, size_t byte) {
  byte = std::min(byte, text.size());
  const size_t line =
      1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<long>(byte), '\n'));
  const size_t nl = byte == 0 ? std::string::npos : text.rfind('\n', byte - 1);
  const size_t column = nl == std::string::npos ? byte : byte - nl - 1;
  return detail::concat("line ", line, ", column ", column + 1);
}

}  // namespace

WaypointsRequest parseWaypointsRequest(const std::string& text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    fail(source, ": invalid JSON at ", lineColumn(text, e.byte > 0 ? e.byte - 1 : 0), ": ", e.what());
  } catch (const json::exception& e) {
    // A number beyond double's range ("1e999") is out_of_range.406, not a parse_error, and has no
    // position: locate the number it quotes.
    const std::string what = e.what();
    const size_t q = what.find('\'');
    const size_t at = q == std::string::npos ? std::string::npos
                                             : text.find(what.substr(q + 1, what.rfind('\'') - q - 1));
    fail(source, ": invalid JSON at ", lineColumn(text, at == std::string::npos ? 0 : at), ": ", what);
  }
  if (!doc.is_object()) fail(source, ": /: expected an object (got ", doc.type_name(), ")");
  WaypointsRequest r;
  for (const auto& [key, value] : doc.items()) {
    const std::string path = "/" + key;
    if (key == "waypoints") {
      if (!value.is_array()) fail(source, ": /waypoints: expected an array (got ", value.type_name(), ")");
      for (size_t i = 0; i < value.size(); ++i)
        r.waypoints.push_back(vector3(value[i], source, path + "/" + std::to_string(i)));
    } else if (key == "v_max") {
      r.v_max = number(value, source, path);
      if (!(r.v_max > 0)) fail(source, ": /v_max: must be > 0 m/s (got ", r.v_max, ")");
    } else if (key == "a_max") {
      r.a_max = number(value, source, path);
      if (!(r.a_max > 0)) fail(source, ": /a_max: must be > 0 m/s^2 (got ", r.a_max, ")");
    } else if (key == "durations") {
      if (!value.is_array()) fail(source, ": /durations: expected an array (got ", value.type_name(), ")");
      std::vector<double> d;
      for (size_t i = 0; i < value.size(); ++i) {
        const std::string p = path + "/" + std::to_string(i);
        d.push_back(number(value[i], source, p));
        if (!(d.back() > 0)) fail(source, ": ", p, ": a duration must be > 0 s (got ", d.back(), ")");
      }
      r.durations = std::move(d);
    } else if (key == "start_velocity") {
      r.start_velocity = vector3(value, source, path);
    } else if (key == "end_velocity") {
      r.end_velocity = vector3(value, source, path);
    } else {
      fail(source, ": ", path,
           ": unknown key (expected waypoints, v_max, a_max, durations, start_velocity, end_velocity)");
    }
  }
  if (!doc.contains("waypoints")) fail(source, ": /waypoints: missing");
  if (r.waypoints.size() < 2)
    fail(source, ": /waypoints: needs at least 2 waypoints (got ", r.waypoints.size(), ")");
  if (r.durations && r.durations->size() + 1 != r.waypoints.size())
    fail(source, ": /durations: ", r.waypoints.size(), " waypoints need ", r.waypoints.size() - 1,
         " durations (got ", r.durations->size(), ")");
  return r;
}

WaypointsRequest readWaypointsFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, ": cannot open for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, ": read error");
  return parseWaypointsRequest(text.str(), path);
}

std::string trajectoryToJson(const MinSnapTrajectory& trajectory, double interval) {
  nlohmann::ordered_json out;  // keys in the documented order
  out["segments"] = nlohmann::ordered_json::array();
  for (const auto& s : trajectory.segments()) {
    nlohmann::ordered_json seg;
    seg["duration"] = s.duration;
    seg["coefficients"] = nlohmann::ordered_json::array();
    for (int axis = 0; axis < 3; ++axis) {
      nlohmann::ordered_json row = nlohmann::ordered_json::array();
      for (int k = 0; k < 8; ++k) row.push_back(s.coefficients(axis, k));
      seg["coefficients"].push_back(row);
    }
    out["segments"].push_back(seg);
  }
  out["total_duration"] = trajectory.duration();
  out["length"] = trajectory.empty() ? 0.0 : trajectory.length();
  out["max_velocity"] = trajectory.empty() ? 0.0 : trajectory.maxVelocity(interval);
  out["max_acceleration"] = trajectory.empty() ? 0.0 : trajectory.maxAcceleration(interval);
  out["snap_cost"] = trajectory.snapCost();
  return out.dump(2);
}

void writeSamplesCsv(std::ostream& out, const MinSnapTrajectory& trajectory, double interval) {
  if (!std::isfinite(interval) || !(interval > 0))
    fail("writeSamplesCsv: interval must be > 0 s (got ", interval, ")");
  out << "t,x,y,z,vx,vy,vz,ax,ay,az,yaw\n";
  if (trajectory.empty()) return;
  out << std::setprecision(10);
  const double end = trajectory.duration();
  const long n = static_cast<long>(std::floor(end / interval + 1e-9));
  for (long k = 0; k <= n + 1; ++k) {
    const double t = k > n ? end : k * interval;
    if (k > n && std::abs(t - n * interval) < 1e-9) break;  // the final time was already written
    const Eigen::Vector3d p = trajectory.position(t), v = trajectory.velocity(t),
                          a = trajectory.acceleration(t);
    out << t << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << v.x() << ',' << v.y() << ',' << v.z()
        << ',' << a.x() << ',' << a.y() << ',' << a.z() << ',' << trajectory.yaw(t) << '\n';
  }
}

}  // namespace glassnav
