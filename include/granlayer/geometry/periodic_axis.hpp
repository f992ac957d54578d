#pragma once
/// \file
/// Arithmetic along one periodic axis, shared by the geometries.

#include <cmath>

namespace granlayer::detail {

/// The image of separation `d` along an axis of period `length` that lies in
/// [−length/2, length/2].
template <class S>
S nearest_image(S d, S length) {
  return d - length * std::round(d / length);
}

/// `x` folded into [0, length). The second test catches `x` a rounding error below a multiple of
/// `length`, which `x − length·floor(x/length)` would map onto `length` itself.
template <class S>
S fold_into_box(S x, S length) {
  S folded = x - length * std::floor(x / length);
  if (folded >= length) folded -= length;
  if (folded < S(0)) folded = S(0);
  return folded;
}

}  // namespace granlayer::detail
