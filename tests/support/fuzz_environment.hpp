#pragma once
// How many cases the randomised tests draw and from which seed: GRANLAYER_FUZZ_SCENES (scenes,
// or cases per property, default 100) and GRANLAYER_FUZZ_SEED (default 1).
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>

#include "granlayer/core/random.hpp"

namespace granlayer::testing {

/// The environment variable `name` as a non-negative integer, `fallback` when unset or empty;
/// a test failure when it is something else.
inline std::uint64_t environment_count(const char* name, std::uint64_t fallback) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return fallback;
  char* end = nullptr;
  const unsigned long long value = std::strtoull(text, &end, 10);
  if (*end != '\0') FAIL(name << " = '" << text << "' is not a non-negative integer");
  return value;
}

inline std::uint64_t fuzz_scenes() { return environment_count("GRANLAYER_FUZZ_SCENES", 100); }
inline std::uint64_t fuzz_seed() { return environment_count("GRANLAYER_FUZZ_SEED", 1); }

/// Case `k`'s generator in stream `kind` of `seed`: each case is drawn from its own stream, so
/// it is the same whatever the number of cases before it.
inline Random fuzz_stream(std::uint64_t seed, std::uint64_t k, std::uint64_t kind) {
  return Random(seed, (kind << 32) + k);
}

/// True with probability `p`.
inline bool chance(Random& random, double p) { return random.uniform() < p; }

}  // namespace granlayer::testing
