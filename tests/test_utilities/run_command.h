#pragma once

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>

namespace hmpc::test {

/// What a command printed and how it exited.
struct CommandOutput {
  int exit_status = -1;  ///< The process's exit status, or -1 if it did not exit normally.
  std::string out;       ///< Standard output.
  std::string err;       ///< Standard error.
};

/// Runs `command` through /bin/sh with standard error sent to a temporary file,
/// and returns what it printed. For tests of the `hmpc` executable only.
inline CommandOutput RunCommand(const std::string& command) {
  char err_path[] = "/tmp/hmpc_test_stderr_XXXXXX";
  const int fd = mkstemp(err_path);
  if (fd >= 0) close(fd);
  CommandOutput result;
  FILE* pipe = popen((command + " 2>" + err_path).c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream err(err_path);
  std::ostringstream text;
  text << err.rdbuf();
  result.err = text.str();
  std::remove(err_path);
  return result;
}

}  // namespace hmpc::test
