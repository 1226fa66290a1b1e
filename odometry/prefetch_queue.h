// Prefetching of per-frame work for the trackers: items make(0), make(1), ... are handed out
// in order, made up to `depth` ahead of the consumer by a worker thread and by the consumer
// itself: when the item it needs is not ready, it makes the next unclaimed one instead of
// waiting. Both matter because tracking time varies from frame to frame (a keyframe's local
// mapping takes ten times a plain frame's tracking) while reading and feature extraction do
// not: the worker keeps going through the slow frames, and on the fast ones the tracker helps
// it. Each item is made once, by whichever thread claims it, so the items (and the trajectory)
// do not depend on timing. Internal to the odometry.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

namespace codedvo::odometry {

template <typename T>
class PrefetchQueue {
 public:
  // Items make(0) .. make(count - 1); depth >= 1; with_worker: start the worker thread (else
  // the consumer makes every item itself, in order).
  PrefetchQueue(size_t count, size_t depth, std::function<T(size_t)> make, bool with_worker)
      : count_(count), depth_(depth < 1 ? 1 : depth), make_(std::move(make)) {
    if (with_worker) worker_ = std::thread([this] { Run(); });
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
    if (worker_.joinable()) worker_.join();
  }

  // The next item in order; rethrows what make threw for it (no item is claimed after a
  // failure; those claimed before it may still be made). Call at most count times.
  T Next() {
    std::unique_lock<std::mutex> lock(mutex_);
    const size_t wanted = consumed_;
    while (true) {
      const auto ready = ready_.find(wanted);
      if (ready != ready_.end()) {
        T item = std::move(ready->second);
        ready_.erase(ready);
        ++consumed_;
        lock.unlock();
        changed_.notify_all();
        return item;
      }
      if (failed_at_ == wanted) std::rethrow_exception(error_);
      if (Claimable()) {
        MakeClaimed(&lock);
      } else {
        changed_.wait(lock);
      }
    }
  }

 private:
  // Under the lock: whether an item within depth of the consumer is unclaimed.
  bool Claimable() const {
    return next_claim_ < count_ && next_claim_ < consumed_ + depth_ && next_claim_ <= failed_at_;
  }

  // Under the lock (released while making): claims the next item, makes it, stores it or its
  // error.
  void MakeClaimed(std::unique_lock<std::mutex>* lock) {
    const size_t i = next_claim_++;
    lock->unlock();
    std::exception_ptr error;
    std::optional<T> item;
    try {
      item.emplace(make_(i));
    } catch (...) {
      error = std::current_exception();
    }
    lock->lock();
    if (error) {
      if (i < failed_at_) failed_at_ = i, error_ = error;
    } else {
      ready_.emplace(i, std::move(*item));
    }
    changed_.notify_all();
  }

  void Run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      changed_.wait(lock, [this] { return stop_ || Claimable() || next_claim_ >= count_; });
      if (stop_ || next_claim_ >= count_ || next_claim_ > failed_at_) return;
      MakeClaimed(&lock);
    }
  }

  const size_t count_, depth_;
  const std::function<T(size_t)> make_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<size_t, T> ready_;                   // Made and not yet handed out.
  size_t next_claim_ = 0;                       // First item nobody has claimed.
  size_t consumed_ = 0;                         // Items handed out.
  size_t failed_at_ = static_cast<size_t>(-1);  // First item whose make threw.
  std::exception_ptr error_;
  bool stop_ = false;
  std::thread worker_;  // Last: started after everything it uses.
};

}  // namespace codedvo::odometry
