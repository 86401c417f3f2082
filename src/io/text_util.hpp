#pragma once
// Private helpers of glassnav::io for the whitespace-separated text files of the TUM layout.

#include "glassnav/error.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace glassnav::io_detail {

/// Whitespace-separated fields of a line.
inline std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

/// The whole token as a finite number, or nothing.
inline std::optional<double> toNumber(std::string_view token) {
  double v = 0;
  const char* end = token.data() + token.size();
  const char* begin = token.data();
  // from_chars rejects a leading '+'; skip one, but not before a second sign ("+-5" is no number).
  if (begin != end && *begin == '+' && (begin + 1 == end || (begin[1] != '-' && begin[1] != '+'))) ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

/// True for blank lines and `#` comments.
inline bool isCommentOrBlank(std::string_view line) {
  for (char c : line) {
    if (c == '#') return true;
    if (!std::isspace(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

/// The whole file as text; throws "file: cannot open".
inline std::string readText(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file.string(), ": cannot open");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

/// Calls fn(line, number) for each '\n'-terminated line (numbers from 1), as std::getline splits them.
template <typename F>
void forEachLine(std::string_view text, F&& fn) {
  std::size_t number = 1;
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    fn(text.substr(0, end), number++);
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
}

}  // namespace glassnav::io_detail
