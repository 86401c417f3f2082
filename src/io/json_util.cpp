#include "json_util.hpp"

#include "text_util.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <fstream>
#include <sstream>

namespace glassnav::io_detail {

namespace {
std::string typeOf(const Json& j) {
  return j.is_number() ? "number" : j.type_name();
}

std::string withoutId(const std::string& what) {
  const auto pos = what.find("] ");
  return pos == std::string::npos ? what : what.substr(pos + 2);
}

bool isFlat(const OrderedJson& j) {
  if (!j.is_array()) return false;
  for (const auto& e : j)
    if (!e.is_number() && !(e.is_array() && !e.empty() && e.front().is_number() && isFlat(e))) return false;
  return true;
}

void prettyInto(const OrderedJson& j, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
  if (j.is_object() && !j.empty()) {
    out += "{\n";
    std::size_t i = 0;
    for (auto it = j.begin(); it != j.end(); ++it, ++i) {
      out += pad + OrderedJson(it.key()).dump() + ": ";
      prettyInto(it.value(), indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += std::string(static_cast<std::size_t>(indent), ' ') + "}";
  } else if (j.is_array() && !j.empty() && !isFlat(j)) {
    out += "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      out += pad;
      prettyInto(j[i], indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += std::string(static_cast<std::size_t>(indent), ' ') + "]";
  } else {
    std::string flat = j.dump();
    if (isFlat(j)) {  // "[1,2]" -> "[1, 2]" for readability
      std::string spaced;
      for (char c : flat) {
        spaced += c;
        if (c == ',') spaced += ' ';
      }
      flat = spaced;
    }
    out += flat;
  }
}
}  // namespace

void checkObject(const Json& j, const std::string& path, std::initializer_list<const char*> allowed) {
  if (!j.is_object()) fail(path.empty() ? "top level" : path, ": expected an object (got ", typeOf(j), ")");
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* key : allowed) known = known || it.key() == key;
    if (known) continue;
    std::string list;
    for (const char* key : allowed) list += (list.empty() ? "" : ", ") + std::string(key);
    fail(child(path, it.key()), ": unknown key (allowed: ", list, ")");
  }
}

const Json& required(const Json& j, const std::string& path, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) fail(child(path, key), ": missing required key");
  return *it;
}

double number(const Json& j, const std::string& path) {
  if (!j.is_number()) fail(path, ": expected a number (got ", typeOf(j), ")");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, ": must be finite (got ", v, ")");
  return v;
}

long long integer(const Json& j, const std::string& path) {
  // Above LLONG_MAX nlohmann stores an unsigned integer; get<long long>() would wrap it negative.
  if (j.is_number_unsigned() && j.get<unsigned long long>() > static_cast<unsigned long long>(LLONG_MAX))
    fail(path, ": integer out of range (got ", j.get<unsigned long long>(), ")");
  if (j.is_number_integer()) return j.get<long long>();
  if (j.is_number()) fail(path, ": expected an integer (got ", j.dump(), ")");
  fail(path, ": expected an integer (got ", typeOf(j), ")");
}

bool boolean(const Json& j, const std::string& path) {
  if (!j.is_boolean()) fail(path, ": expected true or false (got ", typeOf(j), ")");
  return j.get<bool>();
}

std::string string(const Json& j, const std::string& path) {
  if (!j.is_string()) fail(path, ": expected a string (got ", typeOf(j), ")");
  return j.get<std::string>();
}

const Json& array(const Json& j, const std::string& path) {
  if (!j.is_array()) fail(path, ": expected an array (got ", typeOf(j), ")");
  return j;
}

Eigen::Vector3d vec3(const Json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3)
    fail(path, ": expected an array of 3 numbers (got ",
         j.is_array() ? std::to_string(j.size()) + " elements" : typeOf(j), ")");
  return {number(j[0], element(path, 0)), number(j[1], element(path, 1)), number(j[2], element(path, 2))};
}

Json parse(const std::string& text, const std::string& source) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // nlohmann's message reads "[json.exception.parse_error.101] parse error at line 3, column 5: ...".
    fail(source, ": invalid JSON: ", withoutId(e.what()));
  } catch (const Json::exception& e) {
    // A number beyond double's range ("1e999") is out_of_range.406, not a parse_error, and carries no
    // position: locate the number it quotes.
    const std::string what = withoutId(e.what());
    const auto q = what.find('\'');
    const auto at = q == std::string::npos ? std::string::npos
                                           : text.find(what.substr(q + 1, what.rfind('\'') - q - 1));
    if (at == std::string::npos) fail(source, ": invalid JSON: ", what);
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
    const auto nl = at == 0 ? std::string::npos : text.rfind('\n', at - 1);
    fail(source, ": invalid JSON: ", what, " at line ", line, ", column ",
         (nl == std::string::npos ? at : at - nl - 1) + 1);
  }
}

Json readFile(const std::filesystem::path& file) {
  return parse(readText(file), file.string());
}

std::string pretty(const OrderedJson& j) {
  std::string out;
  prettyInto(j, 0, out);
  return out + "\n";
}

void writeText(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) fail(file.string(), ": cannot write");
  out << text;
  out.flush();
  if (!out) fail(file.string(), ": cannot write");
}

}  // namespace glassnav::io_detail
