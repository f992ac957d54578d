#pragma once
/// \file
/// What a forcing policy must provide. Energy enters the two engines in different shapes, so
/// there are two concepts (a policy may model both):
///
/// **EventForcing** (event-driven engine): hooks the engine calls after events.
/// | expression                               | meaning                                       |
/// |------------------------------------------|-----------------------------------------------|
/// | `f.after_pair_collision(ctx, i, j)`      | after spheres i and j collided                |
/// | `f.after_wall_collision(ctx, i, plate)`  | after sphere i hit plate 0 (bottom) or 1 (top)|
///
/// **StepForcing** (time-stepped engine): acts once per time step.
/// | expression                  | meaning                                                    |
/// |-----------------------------|------------------------------------------------------------|
/// | `f.apply(ctx, time, dt)`    | add this step's forcing, at simulated `time`, step `dt`    |
///
/// The context `ctx` is the engine's view for policies (KickContext below): a forcing changes
/// velocities only through `ctx.kick`, so the engine can re-predict exactly the particles it
/// touched and keep its energy accounts.

#include <concepts>

#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

/// The engine's side of a forcing: what hooks may read and change.
/// | expression           | result      | meaning                                            |
/// |----------------------|-------------|----------------------------------------------------|
/// | `ctx.size()`         | `Index`     | number of spheres                                  |
/// | `ctx.velocity(i)`    | `Vec3<S>`   | current velocity of sphere i                       |
/// | `ctx.kick(i, dv)`    | —           | v_i += dv, and i's future events are re-predicted  |
/// | `ctx.random()`       | `Random&`   | the run's generator                                |
/// | `ctx.mass(i)`        | `double`    | optional: m_i, where spheres differ (a mixture)    |
template <class E>
concept KickContext = requires(E ctx, Index i, const Vec3<typename E::scalar_type>& dv) {
  typename E::scalar_type;
  { ctx.size() } -> std::convertible_to<Index>;
  { ctx.velocity(i) } -> std::convertible_to<Vec3<typename E::scalar_type>>;
  ctx.kick(i, dv);
  { ctx.random() } -> std::same_as<Random&>;
};

/// m_i from a context that tells it, 1 from one whose spheres are all alike: a kick that
/// shares an impulse between unequal masses reads its masses through this.
template <class Context>
[[nodiscard]] double mass_in(const Context& ctx, Index i) {
  if constexpr (requires { ctx.mass(i); }) {
    return ctx.mass(i);
  } else {
    (void)ctx;
    (void)i;
    return 1.0;
  }
}

template <class F, class E>
concept EventForcing = KickContext<E> && requires(F f, E& ctx, Index i, Index j, int plate) {
  f.after_pair_collision(ctx, i, j);
  f.after_wall_collision(ctx, i, plate);
};

template <class F, class E>
concept StepForcing = requires(F f, E& ctx, double time, double dt) { f.apply(ctx, time, dt); };

}  // namespace granlayer
