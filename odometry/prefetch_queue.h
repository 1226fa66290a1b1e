// Prefetching of per-frame work for the trackers: one worker thread computes make(0), make(1),
// ... in order, up to `depth` items ahead of the consumer, which takes them in the same order.
// A deeper queue than one frame matters because tracking time varies from frame to frame (a
// keyframe's local mapping takes ten times a plain frame's tracking) while reading and feature
// extraction do not: the worker keeps going through the slow frames, and the tracker catches up
// on the fast ones. The items do not depend on timing, so neither does the trajectory.
// Internal to the odometry.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

namespace codedvo::odometry {

template <typename T>
class PrefetchQueue {
 public:
  // Starts the worker on make(0) .. make(count - 1); depth >= 1.
  PrefetchQueue(size_t count, size_t depth, std::function<T(size_t)> make)
      : count_(count), depth_(depth < 1 ? 1 : depth), make_(std::move(make)) {
    worker_ = std::thread([this] { Run(); });
  }
  PrefetchQueue(const PrefetchQueue&) = delete;
  PrefetchQueue& operator=(const PrefetchQueue&) = delete;
  // Stops the worker after the item it is making, and joins it.
  ~PrefetchQueue() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    worker_.join();
  }

  // The next item in order, waiting for it; rethrows what make threw for it (the worker stops
  // there). Call at most count times.
  T Next() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !ready_.empty() || error_; });
    if (ready_.empty()) std::rethrow_exception(error_);
    T item = std::move(ready_.front());
    ready_.pop_front();
    lock.unlock();
    changed_.notify_all();
    return item;
  }

 private:
  void Run() {
    for (size_t i = 0; i < count_; ++i) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [this] { return stop_ || ready_.size() < depth_; });
        if (stop_) return;
      }
      std::optional<T> item;
      try {
        item.emplace(make_(i));
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (item) ready_.push_back(std::move(*item));
      }
      changed_.notify_all();
      if (!item) return;
    }
  }

  const size_t count_, depth_;
  const std::function<T(size_t)> make_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<T> ready_;
  std::exception_ptr error_;
  bool stop_ = false;
  std::thread worker_;  // Last: started after everything it uses.
};

}  // namespace codedvo::odometry
