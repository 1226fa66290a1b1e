// Helpers shared by the test suites: running the codedvo binary, and catching a codedvo::Error's
// message.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "core/error.h"

namespace codedvo::testing {

struct CliResult {
  int status = -1;     // Exit status, or -1 if the process did not exit normally.
  std::string output;  // stdout, plus stderr when merged.
};

// Runs `CODEDVO_CLI args` through the shell; stderr joins stdout unless merge_stderr is false
// (then it is discarded).
inline CliResult RunCli(const std::string& args, bool merge_stderr = true) {
  const std::string command =
      std::string(CODEDVO_CLI) + " " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  CliResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  char buffer[4096];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0)
    result.output.append(buffer, n);
  const int raw = pclose(pipe);
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return result;
}

// Runs body and returns the message of the codedvo::Error it throws ("" if none).
template <typename Body>
std::string ErrorOf(Body body) {
  try {
    body();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace codedvo::testing
