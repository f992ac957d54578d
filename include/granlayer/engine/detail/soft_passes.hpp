#pragma once
/// \file
/// The soft-sphere engine's passes over plain arrays (engine/time_stepped.hpp): the kicks and
/// the drift, the displacement checks, the plate-contact flags and the contact search of the
/// Verlet list. Functions on `__restrict` pointers and no engine state: GCC vectorises them so,
/// not as member functions reading members. Positions, velocities and the like are 3 × N
/// arrays, x y z of a sphere side by side.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granlayer/core/types.hpp"
#include "granlayer/neighbor/verlet_list.hpp"

namespace granlayer::detail {

/// v += a h and ω += α h (gravity: `fall` = g h), then r += v dt and the accumulators a and α
/// zeroed for the next force evaluation, with the displacement checks against both lists'
/// references (`then`, `near_then`) in the same pass; returns {moved beyond sqrt(limit), moved
/// beyond sqrt(near_limit)}. Fused because the arrays outgrow L1: each separate pass is a trip
/// through L2. Bit-identical to separate passes.
///
/// In blocks of four spheres (twelve scalars), so that gravity, which acts on every third
/// scalar, is a fixed pattern within a block and the block vectorises at any SIMD width that
/// divides twelve. x − 0 is x exactly, so the zeros of the pattern change nothing. The checks
/// are an integer OR of comparisons (see moved_beyond). The body is written out twice, for the
/// blocks and for the rest: through a lambda GCC loses __restrict and checks for aliasing block
/// by block.
template <class S, bool Gravity, bool Rotates>
inline std::array<bool, 2> kick_drift_pass(Index n, S* __restrict x, S* __restrict v,
                                           S* __restrict a, S* __restrict w, S* __restrict alpha,
                                           S h, S dt, S fall, const S* __restrict then,
                                           const S* __restrict near_then, S limit,
                                           S near_limit) {
  constexpr int block = 12;
  S pattern[block];
  for (int j = 0; j < block; ++j) pattern[j] = j % 3 == 2 ? fall : S(0);
  int far = 0;
  int near_far = 0;
  const Index blocks = 3 * n / block;
  for (Index b = 0; b < blocks; ++b) {
    S d2[block];
    S e2[block];
    for (int j = 0; j < block; ++j) {
      const Index k = block * b + j;
      S vk = v[k] + h * a[k];
      if constexpr (Gravity) vk -= pattern[j];
      v[k] = vk;
      const S xk = x[k] + dt * vk;
      x[k] = xk;
      a[k] = S(0);
      if constexpr (Rotates) {
        w[k] += h * alpha[k];
        alpha[k] = S(0);
      }
      const S dk = xk - then[k];
      const S ek = xk - near_then[k];
      d2[j] = dk * dk;
      e2[j] = ek * ek;
    }
    for (int s4 = 0; s4 < 4; ++s4) {
      far |= int(d2[3 * s4] + d2[3 * s4 + 1] + d2[3 * s4 + 2] > limit);
      near_far |= int(e2[3 * s4] + e2[3 * s4 + 1] + e2[3 * s4 + 2] > near_limit);
    }
  }
  for (Index i = 4 * blocks; i < n; ++i) {
    S d2 = 0;
    S e2 = 0;
    for (int c = 0; c < 3; ++c) {
      const Index k = 3 * i + c;
      S vk = v[k] + h * a[k];
      if constexpr (Gravity) vk -= pattern[c];
      v[k] = vk;
      const S xk = x[k] + dt * vk;
      x[k] = xk;
      a[k] = S(0);
      if constexpr (Rotates) {
        w[k] += h * alpha[k];
        alpha[k] = S(0);
      }
      d2 += (xk - then[k]) * (xk - then[k]);
      e2 += (xk - near_then[k]) * (xk - near_then[k]);
    }
    far |= int(d2 > limit);
    near_far |= int(e2 > near_limit);
  }
  return {far != 0, near_far != 0};
}

/// v += a h (gravity: `fall` = g h), ω += α h: the half kick ending a run.
template <class S, bool Gravity, bool Rotates>
inline void kick_pass(Index n, S* __restrict v, const S* __restrict a, S* __restrict w,
                      const S* __restrict alpha, S h, S fall) {
  for (Index i = 0; i < n; ++i) {
    v[3 * i] += h * a[3 * i];
    v[3 * i + 1] += h * a[3 * i + 1];
    S vz = v[3 * i + 2] + h * a[3 * i + 2];
    if constexpr (Gravity) vz -= fall;
    v[3 * i + 2] = vz;
  }
  if constexpr (Rotates) {
    for (Index k = 0; k < 3 * n; ++k) w[k] += h * alpha[k];
  } else {
    (void)w;
    (void)alpha;
    (void)fall;
  }
}

/// Whether some sphere has moved further than sqrt(`limit`) from `then`, and than
/// sqrt(`near_limit`) from `near_then`, in one pass. An integer OR of comparisons rather than
/// a max-reduction: std::max is not associative to the compiler (NaN), so a max chains every
/// sphere through one register (4 cycles of latency each) and keeps the loop scalar; the OR
/// vectorises (with AVX2 or better; GCC keeps the stride-3 loads scalar for plain SSE2). A NaN
/// displacement compares false in both forms.
template <class S>
inline std::array<bool, 2> moved_beyond(Index n, const S* __restrict now,
                                        const S* __restrict then, const S* __restrict near_then,
                                        S limit, S near_limit) {
  int far = 0;
  int near_far = 0;
  for (Index i = 0; i < n; ++i) {
    S d2 = 0;
    S e2 = 0;
    for (int c = 0; c < 3; ++c) {
      const S dk = now[3 * i + c] - then[3 * i + c];
      const S ek = now[3 * i + c] - near_then[3 * i + c];
      d2 += dk * dk;
      e2 += ek * ek;
    }
    far |= int(d2 > limit);
    near_far |= int(e2 > near_limit);
  }
  return {far != 0, near_far != 0};
}

/// flags[i] = 1 if sphere i (of radius `radius`) overlaps a plate, the bottom one at height
/// `bottom` or the lid at `top`, or its height is NaN; else 0.
template <class S>
inline void flag_plate_contacts(Index n, const S* __restrict x, std::uint8_t* __restrict flags,
                                S radius, S bottom, S top) {
  for (Index i = 0; i < n; ++i) {
    const S z = x[3 * i + 2];
    const S low = radius - (z - bottom);
    const S high = z + radius - top;
    flags[i] = std::uint8_t(!(low <= 0) | !(high <= 0));
  }
}

/// The pairs of `list` in contact at positions `x` (spheres of diameter `sigma`), into
/// `touching` as indices into the list; returns how many. The first of the two passes of the
/// sphere–sphere forces: a branch-free distance filter (most listed pairs are not in contact,
/// and a branch on each would be mispredicted often), then the kernel runs on these alone.
template <class S>
inline std::size_t find_touching(const VerletList<S>& list, const S* x, S sigma,
                                 std::vector<std::int32_t>& touching) {
  const std::int32_t* firsts = list.firsts().data();
  const std::int32_t* seconds = list.seconds().data();
  const std::uint8_t* codes = list.shift_codes().data();
  const S sigma2 = sigma * sigma;
  const Index end = list.pair_count();
  touching.resize(std::size_t(end));
  std::int32_t* found = touching.data();
  std::size_t count = 0;
  const Index unshifted_end = list.unshifted_count();
  for (Index k = 0; k < unshifted_end; ++k) {
    const Index i = firsts[k];
    const Index j = seconds[k];
    const S dx = x[3 * i] - x[3 * j];
    const S dy = x[3 * i + 1] - x[3 * j + 1];
    const S dz = x[3 * i + 2] - x[3 * j + 2];
    found[count] = std::int32_t(k);
    count += std::size_t(dx * dx + dy * dy + dz * dz < sigma2);
  }
  for (Index k = unshifted_end; k < end; ++k) {
    const Index i = firsts[k];
    const Index j = seconds[k];
    const Vec3<S>& shift = list.shift(codes[k]);
    const S dx = x[3 * i] - x[3 * j] + shift[0];
    const S dy = x[3 * i + 1] - x[3 * j + 1] + shift[1];
    const S dz = x[3 * i + 2] - x[3 * j + 2] + shift[2];
    found[count] = std::int32_t(k);
    count += std::size_t(dx * dx + dy * dy + dz * dz < sigma2);
  }

  return count;
}

}  // namespace granlayer::detail
