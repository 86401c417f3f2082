#pragma once
// Private helpers of glassnav::io: strict JSON access whose errors name the JSON path, and a compact
// pretty-printer (numeric arrays on one line).

#include "glassnav/error.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <initializer_list>
#include <string>

namespace glassnav::io_detail {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

inline std::string child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
inline std::string element(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}
/// Message prefix for a JSON path: "path: ", or "" at the root.
inline std::string at(const std::string& path) {
  return path.empty() ? std::string() : path + ": ";
}

/// Throws "path: expected an object (got array)" unless `j` is an object, then rejects keys not in
/// `allowed`: "path.colour: unknown key (allowed: min, max, color)".
void checkObject(const Json& j, const std::string& path, std::initializer_list<const char*> allowed);
/// The member `key` of object `j`; throws "path.key: missing required key".
const Json& required(const Json& j, const std::string& path, const char* key);
/// A finite number; throws "path: expected a number (got string)".
double number(const Json& j, const std::string& path);
/// An integer; throws "path: expected an integer (got 2.5)".
long long integer(const Json& j, const std::string& path);
bool boolean(const Json& j, const std::string& path);
std::string string(const Json& j, const std::string& path);
/// An array; throws "path: expected an array (got object)".
const Json& array(const Json& j, const std::string& path);
/// [x, y, z] of finite numbers; throws "path: expected an array of 3 numbers".
Eigen::Vector3d vec3(const Json& j, const std::string& path);

inline OrderedJson toJson(const Eigen::Vector3d& v) {
  return OrderedJson::array({v.x(), v.y(), v.z()});
}

/// Parses JSON text; throws "source: invalid JSON: <parser message with line and column>".
Json parse(const std::string& text, const std::string& source);
/// Reads and parses a file; throws "file: cannot open" or "file: invalid JSON: ...".
Json readFile(const std::filesystem::path& file);
/// Indented JSON with arrays of numbers (and arrays of such arrays) on one line.
std::string pretty(const OrderedJson& j);
/// Writes text to a file; throws "file: cannot write".
void writeText(const std::filesystem::path& file, const std::string& text);
/// Runs `fn`, prefixing the message of a glassnav::Error it throws with `prefix` and `separator`
/// ("file.json" + ": ", or the JSON path "panes[2]" + ".").
template <typename F>
auto withPrefix(const std::string& prefix, F&& fn, const char* separator = ": ") -> decltype(fn()) {
  try {
    return fn();
  } catch (const Error& e) {
    throw Error(prefix + separator + e.what());
  }
}

}  // namespace glassnav::io_detail
