// A thread-safe progress bar with ETA on stderr. Silent when disabled (tests, --quiet) so that
// only main decides what the user sees.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace codedvo {

class ProgressBar {
 public:
  // total: number of items; enabled: draw at all (callers pass e.g. isatty(stderr)).
  ProgressBar(std::string label, int total, bool enabled);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Marks count more items done and redraws at most a few times per second.
  void Advance(int count = 1);
  // Text drawn after the counts from now on (e.g. "12.3 fps, 100 % tracked").
  void SetStatus(std::string status);

 private:
  void Draw(bool final);

  std::string label_;
  int total_;
  bool enabled_;
  int done_ = 0;
  std::string status_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  std::mutex mutex_;
};

// True if stderr is a terminal.
bool StderrIsTerminal();

// Wall seconds since start (steady clock), for the figures of run records.
double SecondsSince(std::chrono::steady_clock::time_point start);

}  // namespace codedvo
