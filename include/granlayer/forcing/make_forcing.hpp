#pragma once
/// \file
/// One way to build any forcing from its settings, for code that picks the forcing type at
/// compile time and its settings at run time (runners, randomised tests): the event-driven
/// forcings (GlobalKick, LocalKick, HotWall) from KickOptions, the time-stepped ones
/// (TimedKicks<…>) from TimedKickOptions, and NoForcing from either, ignoring them.

#include <concepts>
#include <type_traits>

#include "granlayer/forcing/none.hpp"

namespace granlayer {

/// The forcing `F` with `settings` (NoForcing needs none). Throws what F's constructor throws
/// for settings out of range.
template <class F, class Settings>
  requires std::same_as<F, NoForcing> || std::constructible_from<F, const Settings&>
[[nodiscard]] F make_forcing(const Settings& settings) {
  if constexpr (std::is_same_v<F, NoForcing>) {
    (void)settings;
    return {};
  } else {
    return F(settings);
  }
}

}  // namespace granlayer
