#pragma once
// The whole text of a file (empty when it cannot be read): tool outputs the tests look into.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace glassnav::test {

inline std::string readFile(const std::filesystem::path& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace glassnav::test
