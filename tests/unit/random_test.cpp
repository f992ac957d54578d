// Unit tests for granlayer/core/random.hpp.
//
// Statistical checks use fixed seeds, so each is deterministic; the bounds are set so that a
// correct generator would fail them with probability below about 1e-6 (5 standard deviations for
// a mean, the 1e-6 upper quantile for a chi-square), while the errors they target (wrong range,
// wrong scale, modulo bias, a lost spare normal) move the statistic far outside them.

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using Catch::Matchers::WithinULP;
using granlayer::Random;

namespace {

// One step of a fixed mix of every kind of draw, so that two generators are compared on all of
// them, in an order that leaves a spare normal cached at some steps and not at others.
struct Draw {
  std::uint64_t bits = 0;
  double u = 0;
  double g1 = 0;
  double g2 = 0;
  double g3 = 0;
  std::uint64_t k = 0;
};

Draw draw_mix(Random& r) {
  Draw d;
  d.bits = r();
  d.u = r.uniform();
  d.g1 = r.normal();  // odd number of normals per step: the spare alternates between steps
  d.g2 = r.normal();
  d.g3 = r.normal();
  d.k = r.below(1000);
  return d;
}

// Exact equality of two draws (WithinULP with 0 ulps is bitwise equality for finite doubles).
void check_same(const Draw& a, const Draw& b) {
  CHECK(a.bits == b.bits);
  CHECK_THAT(a.u, WithinULP(b.u, 0));
  CHECK_THAT(a.g1, WithinULP(b.g1, 0));
  CHECK_THAT(a.g2, WithinULP(b.g2, 0));
  CHECK_THAT(a.g3, WithinULP(b.g3, 0));
  CHECK(a.k == b.k);
}

}  // namespace

TEST_CASE("Random: same seed and stream give the same sequence", "[random]") {
  Random a(12345, 7);
  Random b(12345, 7);
  for (int i = 0; i < 200; ++i) check_same(draw_mix(a), draw_mix(b));
  CHECK(a == b);
}

TEST_CASE("Random: different streams, seeds and seed halves give different sequences",
          "[random]") {
  // Two independent 64-bit sequences agree at a given position with probability 2^-64, so any
  // coincidence among the first 100 outputs means the two generators share their state.
  auto differ_everywhere = [](Random x, Random y) {
    int equal = 0;
    for (int i = 0; i < 100; ++i) equal += (x() == y()) ? 1 : 0;
    return equal == 0;
  };
  CHECK(differ_everywhere(Random(1, 0), Random(1, 1)));
  CHECK(differ_everywhere(Random(1, 0), Random(2, 0)));
  // Seed and stream are not interchangeable.
  CHECK(differ_everywhere(Random(3, 5), Random(5, 3)));
  // The high 32 bits of seed and stream are used, not truncated away.
  CHECK(differ_everywhere(Random(1, 0), Random(1 + (std::uint64_t(1) << 32), 0)));
  CHECK(differ_everywhere(Random(1, 0), Random(1, std::uint64_t(1) << 32)));
  CHECK_FALSE(Random(1, 0) == Random(1, 1));
}

TEST_CASE("Random: the raw stream is std::mt19937_64 seeded with the documented seed_seq",
          "[random]") {
  // Reference 1 (C++ standard, [rand.predef]): the 10000th output of a default-constructed
  // std::mt19937_64 is 9981545732273789042. The saved-state format is the engine's standard text
  // followed by the spare flag and bits, so the default engine's state can be loaded into Random
  // and must reproduce that value: the library adds nothing to the raw stream.
  std::mt19937_64 standard_engine;
  std::ostringstream text;
  text << standard_engine << " 0 0";
  Random r(99);
  r.set_state(text.str());
  std::uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = r();
  CHECK(x == 9981545732273789042ULL);

  // Reference 2 (the header's comment): Random(seed, stream) seeds the engine with
  // std::seed_seq{lo(seed), hi(seed), lo(stream), hi(stream)}.
  const std::uint64_t seed = 0x0123456789abcdefULL;
  const std::uint64_t stream = 0xfedcba9876543210ULL;
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(stream),
                         static_cast<std::uint32_t>(stream >> 32)};
  std::mt19937_64 engine(sequence);
  Random g(seed, stream);
  int mismatches = 0;
  for (int i = 0; i < 10000; ++i) mismatches += (g() == engine()) ? 0 : 1;
  CHECK(mismatches == 0);
  CHECK(Random::min() == std::mt19937_64::min());
  CHECK(Random::max() == std::mt19937_64::max());
}

TEST_CASE("Random: uniform() is the top 53 bits of the raw output times 2^-53", "[random]") {
  // The documented conversion, rebuilt from the raw stream of an identical generator.
  Random a(2024, 3);
  Random b(2024, 3);
  for (int i = 0; i < 1000; ++i) {
    const double expected = static_cast<double>(b() >> 11) * 0x1.0p-53;
    CHECK_THAT(a.uniform(), WithinULP(expected, 0));
  }
}

TEST_CASE("Random: uniform() lies in 0 <= u < 1 with mean 1/2 and variance 1/12", "[random]") {
  // U(0,1): mean 1/2, variance 1/12, E[(u-1/2)^4] = 1/80. With n draws the sample mean has
  // sd sqrt(1/(12 n)) and the sample variance (about the known mean) has
  // sd sqrt((1/80 - 1/144)/n) = sqrt(1/(180 n)). Allow 5 sd.
  Random r(7, 0);
  const int n = 400000;
  double sum = 0;
  double sum_sq = 0;
  double lo = 1;
  double hi = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
    sum_sq += (u - 0.5) * (u - 0.5);
  }
  const double dn = n;
  CHECK(lo >= 0.0);
  CHECK(hi < 1.0);
  CHECK_THAT(sum / dn, WithinAbs(0.5, 5 * std::sqrt(1.0 / (12 * dn))));
  CHECK_THAT(sum_sq / dn, WithinAbs(1.0 / 12.0, 5 * std::sqrt(1.0 / (180 * dn))));

}

TEST_CASE("Random: uniform(lo, hi) lies in lo <= u < hi with mean (lo + hi)/2", "[random]") {
  // U(lo, hi): mean (lo + hi)/2, sd (hi - lo)/sqrt(12); sample mean within 5 sd/sqrt(n).
  Random r(8, 1);
  const double lo = -3.0;
  const double hi = 5.0;
  const int n = 100000;
  double sum = 0;
  bool inside = true;
  for (int i = 0; i < n; ++i) {
    const double x = r.uniform(lo, hi);
    inside = inside && x >= lo && x < hi;
    sum += x;
  }
  CHECK(inside);
  CHECK_THAT(sum / n, WithinAbs(1.0, 5 * (hi - lo) / std::sqrt(12.0 * n)));
}

TEST_CASE("Random: below(n) is uniform on 0 <= k < n for small n (chi-square)", "[random]") {
  // Pearson's statistic X^2 = sum (O - E)^2 / E over the n outcomes is chi-square with n - 1
  // degrees of freedom for an unbiased generator. Thresholds: the 1e-6 upper quantiles of the
  // chi-square distribution (computed from the regularised incomplete gamma function; for 1 dof it
  // is 4.892^2, for 2 dof -2 ln 1e-6).
  struct Case {
    std::uint64_t n;
    double threshold;
  };
  const std::array<Case, 6> cases{{{2, 23.928},
                                   {3, 27.631},
                                   {5, 33.377},
                                   {7, 38.258},
                                   {10, 44.811},
                                   {100, 180.792}}};
  Random r(31337, 2);
  for (const Case& c : cases) {
    const int draws = 200000;
    std::vector<long> counts(static_cast<std::size_t>(c.n), 0);
    bool in_range = true;
    for (int i = 0; i < draws; ++i) {
      const std::uint64_t k = r.below(c.n);
      if (k >= c.n) {
        in_range = false;
        continue;
      }
      ++counts[static_cast<std::size_t>(k)];
    }
    const double expected = static_cast<double>(draws) / static_cast<double>(c.n);
    double chi2 = 0;
    for (const long o : counts) {
      const double diff = static_cast<double>(o) - expected;
      chi2 += diff * diff / expected;
    }
    INFO("n = " << c.n << ", chi-square = " << chi2 << ", threshold = " << c.threshold);
    CHECK(in_range);
    CHECK(chi2 < c.threshold);
  }
}

TEST_CASE("Random: below(n) has no modulo or multiply-shift bias for n near 2^64", "[random]") {
  // n = 3 * 2^62, where the two classic shortcuts are grossly biased:
  //  - a plain x % n hits [0, 2^62) with probability 1/2 instead of 1/3 (x in [0, 2^62) and
  //    x in [n, 2^64) both land there);
  //  - floor(x n / 2^64) without Lemire's rejection step maps two x onto every k divisible by 3
  //    (k = floor(3x/4)) and one onto the others, so P(k % 3 == 0) = 1/2 instead of 1/3.
  // For an unbiased draw each indicator is Bernoulli(1/3); its mean over m draws has sd
  // sqrt((1/3)(2/3)/m); allow 5 sd, far from 1/2.
  Random r(5, 5);
  const std::uint64_t n = 3 * (std::uint64_t(1) << 62);
  const std::uint64_t quarter = std::uint64_t(1) << 62;
  const int m = 100000;
  int low = 0;
  int multiple_of_3 = 0;
  bool in_range = true;
  for (int i = 0; i < m; ++i) {
    const std::uint64_t k = r.below(n);
    in_range = in_range && k < n;
    low += k < quarter ? 1 : 0;
    multiple_of_3 += k % 3 == 0 ? 1 : 0;
  }
  const double bound = 5 * std::sqrt(2.0 / 9.0 / m);
  CHECK(in_range);
  CHECK_THAT(double(low) / m, WithinAbs(1.0 / 3.0, bound));
  CHECK_THAT(double(multiple_of_3) / m, WithinAbs(1.0 / 3.0, bound));

  // The largest n: every value is allowed except 2^64 - 1.
  Random big(6);
  for (int i = 0; i < 1000; ++i) CHECK(big.below(~std::uint64_t(0)) < ~std::uint64_t(0));
}

TEST_CASE("Random: below(1) is always 0 and below(0) throws ParameterError naming n",
          "[random]") {
  Random r(11);
  bool all_zero = true;
  for (int i = 0; i < 1000; ++i) all_zero = all_zero && r.below(1) == 0;
  CHECK(all_zero);

  const Random before = r;
  try {
    (void)r.below(0);
    FAIL("below(0) did not throw");
  } catch (const granlayer::ParameterError& e) {
    CHECK(e.parameter() == "n");
  }
  CHECK(r == before);  // the failed call drew nothing
}

TEST_CASE("Random: normal() has mean 0, variance 1, fourth moment 3", "[random]") {
  // For N(0,1): E[x] = 0, E[x^2] = 1, E[x^4] = 3, and Var[x] = 1, Var[x^2] = 2,
  // Var[x^4] = E[x^8] - 9 = 105 - 9 = 96. Each sample moment of n draws has sd sqrt(Var/n);
  // allow 5 sd. P(|x| < 1) = erf(1/sqrt 2) = 0.682689, binomial sd sqrt(p(1-p)/n). The polar
  // method makes pairs: the lag-1 correlation of consecutive draws has sd 1/sqrt(n).
  Random r(424242, 9);
  const int n = 400000;
  const double dn = n;
  double m1 = 0;
  double m2 = 0;
  double m4 = 0;
  double lag = 0;
  long inside_one = 0;
  double previous = r.normal();
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    m1 += x;
    m2 += x * x;
    m4 += x * x * x * x;
    lag += x * previous;
    inside_one += std::abs(x) < 1.0 ? 1 : 0;
    previous = x;
  }
  CHECK_THAT(m1 / dn, WithinAbs(0.0, 5 * std::sqrt(1.0 / dn)));
  CHECK_THAT(m2 / dn, WithinAbs(1.0, 5 * std::sqrt(2.0 / dn)));
  CHECK_THAT(m4 / dn, WithinAbs(3.0, 5 * std::sqrt(96.0 / dn)));
  CHECK_THAT(lag / dn, WithinAbs(0.0, 5 * std::sqrt(1.0 / dn)));
  const double p = std::erf(1.0 / std::sqrt(2.0));
  CHECK_THAT(double(inside_one) / dn, WithinAbs(p, 5 * std::sqrt(p * (1 - p) / dn)));
}

TEST_CASE("Random: normal(mean, sd) is mean + sd * normal()", "[random]") {
  // Same generator state, so the affine map must hold draw by draw.
  Random a(77);
  Random b(77);
  for (int i = 0; i < 101; ++i) {
    const double z = b.normal();
    CHECK_THAT(a.normal(2.5, 0.3), WithinULP(2.5 + 0.3 * z, 0));
  }
}

TEST_CASE("Random: state()/set_state continues the sequence exactly, spare normal included",
          "[random]") {
  for (const int normals_before : {0, 1, 2, 3}) {
    INFO("normal() calls before saving: " << normals_before);
    Random original(2718, 28);
    for (int i = 0; i < 17; ++i) (void)original();
    for (int i = 0; i < normals_before; ++i) (void)original.normal();
    const std::string saved = original.state();

    Random copy(1);  // a generator in an unrelated state
    copy.set_state(saved);
    CHECK(copy == original);
    for (int i = 0; i < 50; ++i) check_same(draw_mix(original), draw_mix(copy));
  }
}

TEST_CASE("Random: save/restore through streams continues the sequence exactly", "[random]") {
  Random original(31, 41);
  (void)original.normal();  // odd count: a spare normal is cached in the saved state
  (void)original.uniform();
  std::stringstream buffer;
  original.save(buffer);

  Random copy(59, 26);
  copy.restore(buffer);
  CHECK(copy == original);
  // The first normal after restoring is the cached spare; it must match, and the raw stream
  // after it too (a spare regenerated from the engine would shift the stream).
  CHECK_THAT(copy.normal(), WithinULP(original.normal(), 0));
  CHECK(copy() == original());
  for (int i = 0; i < 50; ++i) check_same(draw_mix(original), draw_mix(copy));
}

TEST_CASE("Random: reseed restarts the sequence and drops a cached spare normal", "[random]") {
  Random a(3, 4);
  (void)a.normal();  // a spare is now cached
  a.reseed(3, 4);
  Random fresh(3, 4);
  CHECK(a == fresh);
  for (int i = 0; i < 20; ++i) check_same(draw_mix(a), draw_mix(fresh));
}

TEST_CASE("Random: equality compares the whole state", "[random]") {
  Random a(10);
  Random b(10);
  CHECK(a == b);
  (void)a.normal();
  CHECK_FALSE(a == b);  // a has a spare cached and has advanced
  (void)b.normal();
  CHECK(a == b);
  (void)a();
  CHECK_FALSE(a == b);
}

TEST_CASE("Random: restoring invalid text throws RuntimeError and leaves the generator unchanged",
          "[random]") {
  Random source(100, 1);
  (void)source.normal();
  const std::string valid = source.state();

  // Engine text with a has_spare token that is not 0/1, and with garbage spare bits.
  std::mt19937_64 engine(5);
  std::ostringstream bad_flag;
  bad_flag << engine << " 2 0";
  std::ostringstream bad_bits;
  bad_bits << engine << " 1 xyz";

  const std::vector<std::string> invalid{
      "",
      "garbage",
      "not a saved generator state 1 2 3",
      valid.substr(0, valid.size() / 2),            // truncated inside the engine words
      valid.substr(0, valid.rfind(' ')),            // the spare bits missing
      bad_flag.str(),
      bad_bits.str(),
  };
  for (const std::string& text : invalid) {
    INFO("text: \"" << text.substr(0, 40) << "\"");
    Random r(8, 8);
    (void)r.normal();  // some non-trivial state, spare cached
    const Random before = r;
    CHECK_THROWS_AS(r.set_state(text), granlayer::RuntimeError);
    CHECK(r == before);
    // and it goes on exactly as an untouched copy would
    Random untouched = before;
    check_same(draw_mix(r), draw_mix(untouched));

    std::istringstream in(text);
    CHECK_THROWS_AS(r.restore(in), granlayer::RuntimeError);
  }
}

TEST_CASE("Random: works with standard algorithms as a UniformRandomBitGenerator", "[random]") {
  // std::shuffle's result is implementation-defined, but it must be a permutation and be
  // reproducible for one seed on one platform.
  std::vector<int> a(50);
  for (int i = 0; i < 50; ++i) a[static_cast<std::size_t>(i)] = i;
  std::vector<int> b = a;
  Random ra(1);
  Random rb(1);
  std::shuffle(a.begin(), a.end(), ra);
  std::shuffle(b.begin(), b.end(), rb);
  CHECK(a == b);
  std::vector<int> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 50; ++i) CHECK(sorted[static_cast<std::size_t>(i)] == i);
}
