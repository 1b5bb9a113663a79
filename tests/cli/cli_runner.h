// Runs the geomocap binary as a user would and captures what they see.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace geomocap::test {

struct CliResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

inline CliResult RunCli(const std::string& args) {
  CliResult r;
  const std::string command = std::string(GEOMOCAP_CLI) + " " + args + " 2>&1";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace geomocap::test
