#pragma once
/// \file
/// Arithmetic along one periodic axis, shared by the geometries.

#include <cmath>

namespace granlayer::detail {

/// The image of separation `d` along an axis of period `length` that lies in
/// [−length/2, length/2] (either end for an exact tie). floor(x + 1/2) rather than round(x):
/// GCC inlines floor but calls libm for round, which made neighbour loops twice as slow.
template <class S>
S nearest_image(S d, S length) {
  return d - length * std::floor(d / length + S(0.5));
}

/// The periods to add to `d`, the separation of two coordinates both inside [0, length), to
/// reach its nearest image: −1, 0 or +1. Two comparisons, where nearest_image, which takes any
/// separation, needs a division and a floor.
template <class S>
int nearest_image_shift(S d, S length) {
  const S half = length / 2;
  return int(d < -half) - int(d > half);
}

/// `x` folded into [0, length). `std::fmod` is exact, so no rounding error enters for any
/// finite `x` (a formula with floor(x / length) overflows for |x| near the largest double).
/// Adding `length` to a tiny negative remainder can round up to `length` itself; that case
/// folds to 0.
/// A value already inside returns at once (what fmod would give, exactly): fmod is a libm call
/// of some 20 ns, and most values folded are inside.
template <class S>
S fold_into_box(S x, S length) {
  if (x >= S(0) && x < length) return x;
  S folded = std::fmod(x, length);
  if (folded < S(0)) folded += length;
  if (folded >= length) folded = S(0);
  return folded;
}

}  // namespace granlayer::detail
