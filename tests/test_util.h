// Helpers shared by the test suites: running the codedvo binary, catching a codedvo::Error's
// message, and capturing what a call writes to stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <functional>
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

// What file descriptor 2 received while body ran (body must not throw). A library's default
// handler (libpng's) writes with fprintf(stderr), so the descriptor itself is redirected, into a
// temporary file, not std::cerr.
inline std::string StderrDuring(const std::function<void()>& body) {
  std::fflush(stderr);
  std::FILE* capture = std::tmpfile();
  if (!capture) return "(cannot capture stderr: no temporary file)";
  const int saved = dup(2);
  dup2(fileno(capture), 2);
  body();
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  std::rewind(capture);
  std::string text;
  char buffer[512];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), capture)) > 0)
    text.append(buffer, n);
  std::fclose(capture);
  return text;
}

}  // namespace codedvo::testing
