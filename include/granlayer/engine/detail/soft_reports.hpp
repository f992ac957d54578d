#pragma once
/// \file
/// What the soft-sphere engine refuses, and how it says so (engine/time_stepped.hpp): options
/// out of range, a time step at the stability limit, spheres outside the plates, contacts too
/// deep, a sphere that left the plates during a run.

#include <limits>
#include <string>

#include "granlayer/collision/contact_kernels.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/engine/time_stepped_setup.hpp"
#include "granlayer/geometry/slab.hpp"

namespace granlayer::detail {

/// `slab`, once valid (ParameterError otherwise).
template <class S>
const Slab<S>& validated(const Slab<S>& slab) {
  slab.validate();
  return slab;
}

/// `options`, once every field is in range (ParameterError otherwise).
template <class S>
TimeStepOptions<S> validated(TimeStepOptions<S> options) {
  require_in_range("steps_per_contact", options.steps_per_contact, S(2),
                   std::numeric_limits<S>::max(), "[2, inf)");
  require_in_range("skin", options.skin, S(0), S(2), "[0, 2] (in diameters)");
  require_in_range("near_margin", options.near_margin, S(0), S(2), "[0, 2] (in diameters)");
  require_in_range("threads", options.threads, 1, 1024, "[1, 1024]");
  if (options.thread_shares != ThreadShares::equal &&
      options.thread_shares != ThreadShares::by_speed) {
    throw ParameterError("thread_shares", "granlayer: parameter 'thread_shares' = " +
                                              std::to_string(int(options.thread_shares)) +
                                              " is not a ThreadShares; allowed: equal, by_speed");
  }
  // The smallest normal number stands for "above 0": no limit below it means anything.
  require_in_range("overlap_limit", options.overlap_limit, std::numeric_limits<S>::min(), S(1),
                   "(0, 1] (in diameters)");
  return options;
}

/// Refuses a dt at or above the contact law's stability limit (its step_limit()), for
/// spheres that rotate or not; `steps_per_contact` is the option dt came from.
template <class Collision, class S>
void require_stable_step(const Collision& collision, bool rotates, S dt, S steps_per_contact) {
  const StepLimit<S> limit = collision.step_limit(rotates);
  if (!(dt < limit.dt)) {
    throw ParameterError("steps_per_contact",
                         "granlayer: parameter 'steps_per_contact' = " +
                             format_value(steps_per_contact) + " gives dt = " + format_value(dt) +
                             " at or above the stability limit " + format_value(limit.dt) +
                             " = " + limit.bound + "; allowed: > " +
                             format_value(collision.contact_time() / limit.dt));
  }
}

/// Refuses a sphere at `positions` not strictly between the plates, at `bottom` and
/// `bottom + height`, or not finite.
template <class S>
void check_inside_plates(const Matrix3X<S>& positions, S bottom, S height) {
  for (Index i = 0; i < positions.cols(); ++i) {
    const S z = positions(2, i);
    if (!(z > bottom && z < bottom + height) || !positions.col(i).allFinite()) {
      throw ParameterError("positions", "granlayer: parameter 'positions': sphere " +
                                            std::to_string(i) + " has z = " + format_value(z) +
                                            "; allowed: strictly between the plates, (" +
                                            format_value(bottom) + ", " +
                                            format_value(bottom + height) + ")");
    }
  }
}

/// A contact deeper than `overlap_limit`: at the start (`starting`, the state given to the
/// constructor) a ParameterError, later a RuntimeError.
template <class S>
[[noreturn]] void throw_too_deep(const OverlapRecord<S>& contact, bool starting,
                                 S overlap_limit) {
  const std::string who =
      contact.plate < 0
          ? "spheres " + std::to_string(contact.sphere) + " and " + std::to_string(contact.other) +
                " overlap"
          : "sphere " + std::to_string(contact.sphere) + " overlaps the " +
                (contact.plate == 0 ? "bottom plate" : "lid");
  const std::string depth = " by " + format_value(contact.depth) + " diameters";
  const std::string limit = "overlap_limit = " + format_value(overlap_limit);
  if (starting) {
    throw ParameterError("positions", "granlayer: parameter 'positions': " + who + depth +
                                          " at the start; allowed: up to " + limit);
  }
  throw RuntimeError("granlayer: " + who + depth + " at t = " + format_value(contact.time) +
                     ", deeper than " + limit +
                     ": the linear spring-dashpot law holds for small overlaps only. Raise the "
                     "stiffness (" +
                     (contact.plate < 0 ? "young" : "wall_young") +
                     "), lower the impact speeds, or raise overlap_limit (at most 1)");
}

/// A sphere left the plates (at `bottom` and `bottom + height`) at `time`: names the first
/// found outside at `positions` by its user's number, user_index(i).
template <class S, class UserIndex>
[[noreturn]] void throw_escaped(const Matrix3X<S>& positions, S bottom, S height, S time,
                                UserIndex&& user_index) {
  for (Index i = 0; i < positions.cols(); ++i) {
    const S z = positions(2, i);
    if (!(z > bottom && z < bottom + height)) {
      throw RuntimeError("granlayer: sphere " + std::to_string(user_index(i)) +
                         " left the plates at t = " + format_value(time) +
                         " (z = " + format_value(z) + ", plates at " + format_value(bottom) +
                         " and " + format_value(bottom + height) +
                         "): the contacts are too soft for the forcing, or dt too large");
    }
  }
  throw RuntimeError("granlayer: a sphere left the plates at t = " + format_value(time));
}

}  // namespace granlayer::detail
