#pragma once
// Runs a built tool through the shell with stdout and stderr into one log file, and reads files back: the
// end-to-end tool tests' helpers.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace glassnav::test {

/// `tool args > log 2>&1`; returns the exit code (-1: not exited normally).
inline int runShellTool(const std::string& tool, const std::string& args, const std::filesystem::path& log) {
  const std::string cmd = tool + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace glassnav::test
