// The spinning barrier of the soft-sphere engine's thread team: no thread passes round r
// before every thread has written what it wrote before round r, for many rounds in a row.
#include <catch2/catch.hpp>

#include <atomic>
#include <thread>
#include <vector>

#include "granlayer/engine/detail/spin_barrier.hpp"

using granlayer::detail::SpinBarrier;

namespace {

// Each thread writes the round number into its slot, waits, and reads every slot: all must
// hold this round's number. A barrier that let a thread through early would show it a slot
// still holding the round before; one that let a thread on past the next round's writes, a
// slot a round ahead. Returns how many wrong slots were seen.
long count_wrong_slots(int threads, int rounds) {
  SpinBarrier barrier(threads);
  std::vector<std::atomic<int>> slots(static_cast<std::size_t>(threads));
  for (auto& slot : slots) slot.store(-1);
  std::atomic<long> wrong{0};
  std::vector<std::thread> team;
  for (int t = 0; t < threads; ++t) {
    team.emplace_back([&, t] {
      for (int round = 0; round < rounds; ++round) {
        slots[static_cast<std::size_t>(t)].store(round, std::memory_order_relaxed);
        barrier.arrive_and_wait();
        for (const auto& slot : slots) {
          if (slot.load(std::memory_order_relaxed) != round) ++wrong;
        }
        barrier.arrive_and_wait();  // nobody writes the next round before all have read
      }
    });
  }
  for (std::thread& thread : team) thread.join();
  return wrong.load();
}

}  // namespace

TEST_CASE("The spinning barrier holds every thread until all have arrived", "[barrier]") {
  // More threads than this machine's two cores: waiting threads must yield the core.
  for (const int threads : {1, 2, 3, 5}) {
    INFO("threads = " << threads);
    CHECK(count_wrong_slots(threads, 2000) == 0);
  }
}

TEST_CASE("A copied barrier is a fresh one for a team of the same size", "[barrier]") {
  SpinBarrier original(2);
  SpinBarrier copy(original);
  std::thread other([&] { copy.arrive_and_wait(); });
  copy.arrive_and_wait();
  other.join();
  SUCCEED("two threads passed the copy");
}
