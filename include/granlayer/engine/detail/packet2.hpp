#pragma once
/// \file
/// Two doubles in one vector register (SSE2; two plain doubles where it is missing), with the
/// few operations the contact batch needs. Selects are bitwise (and, andnot, or), so they stay
/// in registers: no branch per lane.

#include <cmath>
#include <cstdint>
#include <cstring>

// GRANLAYER_SCALAR_PACKETS forces the plain form (to test it on a machine with SSE2).
#if !defined(GRANLAYER_SCALAR_PACKETS) && \
    (defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2))
#include <emmintrin.h>
#define GRANLAYER_PACKET2_SSE2 1
#endif

namespace granlayer::detail {

#if defined(GRANLAYER_PACKET2_SSE2)

/// A packet of two doubles; comparisons give masks of all-one or all-zero lanes.
struct Packet2 {
  static constexpr int lanes = 2;
  __m128d value;
};
inline Packet2 set1(double x) { return {_mm_set1_pd(x)}; }
/// (first, first + 1).
inline Packet2 counting_from(double first) { return {_mm_set_pd(first + 1, first)}; }
inline Packet2 load(const double* p) { return {_mm_loadu_pd(p)}; }
inline void store(double* p, Packet2 a) { _mm_storeu_pd(p, a.value); }
inline Packet2 operator+(Packet2 a, Packet2 b) { return {_mm_add_pd(a.value, b.value)}; }
inline Packet2 operator-(Packet2 a, Packet2 b) { return {_mm_sub_pd(a.value, b.value)}; }
inline Packet2 operator*(Packet2 a, Packet2 b) { return {_mm_mul_pd(a.value, b.value)}; }
inline Packet2 operator/(Packet2 a, Packet2 b) { return {_mm_div_pd(a.value, b.value)}; }
inline Packet2 sqrt(Packet2 a) { return {_mm_sqrt_pd(a.value)}; }
/// Per lane a > b ? a : b, and b where either is NaN.
inline Packet2 max(Packet2 a, Packet2 b) { return {_mm_max_pd(a.value, b.value)}; }
inline Packet2 less(Packet2 a, Packet2 b) { return {_mm_cmplt_pd(a.value, b.value)}; }
inline Packet2 operator&(Packet2 a, Packet2 b) { return {_mm_and_pd(a.value, b.value)}; }
/// Per lane: `mask` set ? a : b.
inline Packet2 select(Packet2 mask, Packet2 a, Packet2 b) {
  return {_mm_or_pd(_mm_andnot_pd(mask.value, b.value), _mm_and_pd(mask.value, a.value))};
}

#else

struct Packet2 {
  static constexpr int lanes = 2;
  double value[2];
};
namespace packet2 {
inline double mask_of(bool set) {
  const std::uint64_t bits = set ? ~std::uint64_t(0) : 0;
  double out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}
inline std::uint64_t bits_of(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return bits;
}
inline double from_bits(std::uint64_t bits) {
  double out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}
}  // namespace packet2
inline Packet2 set1(double x) { return {{x, x}}; }
inline Packet2 counting_from(double first) { return {{first, first + 1}}; }
inline Packet2 load(const double* p) { return {{p[0], p[1]}}; }
inline void store(double* p, Packet2 a) { p[0] = a.value[0], p[1] = a.value[1]; }
inline Packet2 operator+(Packet2 a, Packet2 b) {
  return {{a.value[0] + b.value[0], a.value[1] + b.value[1]}};
}
inline Packet2 operator-(Packet2 a, Packet2 b) {
  return {{a.value[0] - b.value[0], a.value[1] - b.value[1]}};
}
inline Packet2 operator*(Packet2 a, Packet2 b) {
  return {{a.value[0] * b.value[0], a.value[1] * b.value[1]}};
}
inline Packet2 operator/(Packet2 a, Packet2 b) {
  return {{a.value[0] / b.value[0], a.value[1] / b.value[1]}};
}
inline Packet2 sqrt(Packet2 a) { return {{std::sqrt(a.value[0]), std::sqrt(a.value[1])}}; }
inline Packet2 max(Packet2 a, Packet2 b) {
  return {{a.value[0] > b.value[0] ? a.value[0] : b.value[0],
           a.value[1] > b.value[1] ? a.value[1] : b.value[1]}};
}
inline Packet2 less(Packet2 a, Packet2 b) {
  return {{packet2::mask_of(a.value[0] < b.value[0]), packet2::mask_of(a.value[1] < b.value[1])}};
}
inline Packet2 operator&(Packet2 a, Packet2 b) {
  using packet2::bits_of, packet2::from_bits;
  return {{from_bits(bits_of(a.value[0]) & bits_of(b.value[0])),
           from_bits(bits_of(a.value[1]) & bits_of(b.value[1]))}};
}
inline Packet2 select(Packet2 mask, Packet2 a, Packet2 b) {
  using packet2::bits_of, packet2::from_bits;
  Packet2 out;
  for (int l = 0; l < 2; ++l) {
    const std::uint64_t m = bits_of(mask.value[l]);
    out.value[l] = from_bits((m & bits_of(a.value[l])) | (~m & bits_of(b.value[l])));
  }
  return out;
}

#endif

}  // namespace granlayer::detail
