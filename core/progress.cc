#include "core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace codedvo {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool StderrIsTerminal() {
  return isatty(fileno(stderr)) != 0;
}

ProgressBar::ProgressBar(std::string label, int total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() {
  if (enabled_ && total_ > 0) Draw(true);
}

void ProgressBar::Advance(int count) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += count;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ > std::chrono::milliseconds(200) || done_ == total_) {
    last_draw_ = now;
    Draw(false);
  }
}

void ProgressBar::SetStatus(std::string status) {
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = std::move(status);
}

void ProgressBar::Draw(bool final) {
  constexpr int kWidth = 30;
  const double fraction = total_ > 0 ? static_cast<double>(done_) / total_ : 1.0;
  const int filled = static_cast<int>(fraction * kWidth);
  const double elapsed_s = SecondsSince(start_);
  const double eta_s = done_ > 0 ? elapsed_s / done_ * (total_ - done_) : 0.0;
  std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d  %.1fs elapsed, ETA %.1fs%s%s", label_.c_str(), filled,
               "##############################", kWidth - filled, "", done_, total_, elapsed_s,
               eta_s, status_.empty() ? "" : "  ", status_.c_str());
  if (final) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace codedvo
