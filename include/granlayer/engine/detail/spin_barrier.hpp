#pragma once
/// \file
/// A barrier for a fixed team of threads that spins instead of sleeping.
///
/// A step of the soft-sphere engine on two threads lasts about 15 µs and crosses two or three
/// barriers. The OpenMP runtime's barrier costs about 2 µs here, std::barrier about 2 µs
/// too (both may sleep in the kernel), a spinning one about 0.3 µs. After a long wait (a thread
/// descheduled, more threads than cores) it yields the core instead of burning it.

#include <atomic>
#include <thread>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace granlayer::detail {

class SpinBarrier {
 public:
  explicit SpinBarrier(int count = 1) : count_(count) {}
  /// A copy is a new barrier for a team of the same size: between rounds a barrier holds
  /// nothing else (so an engine that owns one can be copied while no team runs).
  SpinBarrier(const SpinBarrier& other) : count_(other.count_) {}
  SpinBarrier& operator=(const SpinBarrier& other) {
    reset(other.count_);
    return *this;
  }

  /// Sets the team size; only while no thread waits.
  void reset(int count) {
    count_ = count;
    arrived_.store(0, std::memory_order_relaxed);
  }

  /// Returns once all `count` threads have called it. Whatever a thread wrote before its call
  /// is visible to every thread after theirs.
  void arrive_and_wait() {
    const unsigned round = round_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == count_ - 1) {
      arrived_.store(0, std::memory_order_relaxed);
      round_.store(round + 1, std::memory_order_release);
      return;
    }
    for (long spins = 0; round_.load(std::memory_order_acquire) == round; ++spins) {
      if (spins < (1 << 10)) {
        continue;
      } else if (spins < (1 << 13)) {
        pause();
      } else {
        std::this_thread::yield();
      }
    }
  }

 private:
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#endif
  }

  // On separate cache lines: the arrivals would otherwise invalidate the line the others spin on.
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<unsigned> round_{0};
  int count_;
};

}  // namespace granlayer::detail
