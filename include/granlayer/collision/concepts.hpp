#pragma once
/// \file
/// What a collision model must provide: the `collision` policy of either engine. Two shapes,
/// one per engine.
///
/// **ImpulsiveCollision** (event-driven hard spheres): a collision changes velocities at one
/// instant. The engine decides *when* (predictions, the queue) and *whether the impact is
/// elastic* (the TC model, a sink); the rule decides *what* changes.
/// | expression               | result           | meaning                                    |
/// |--------------------------|------------------|--------------------------------------------|
/// | `R::scalar_type`         | S                | double for the event-driven engine         |
/// | `R::sphere_state`        | type (optional)  | state the engine keeps per sphere for the  |
/// |                          |                  | rule (spin); none if absent                |
/// | `r.pair(PairImpact)`     | `PairChange<S>`  | Δv of both spheres and the energy lost     |
/// | `r.plate(PlateImpact)`   | `PlateChange<S>` | Δv of a sphere at a plate, in the plate's  |
/// |                          |                  | frame, and the energy lost there           |
/// | `r.validate()`           | —                | throws ParameterError naming a bad value   |
/// | `r.rotational_energy(s)` | S (optional)     | kinetic energy of spin a state carries,    |
/// |                          |                  | per unit mass (with `s.rim_velocity`, the  |
/// |                          |                  | spin (σ/2) ω: the engine's spheres spin)   |
/// The impacts (collision/impact.hpp) carry the normal, the relative velocity, the spheres'
/// indices, the engine's elastic decision, the spheres' rule states, which `pair` and `plate`
/// may change (they are called once per impact), and at a plate the least rebound the engine
/// will give (the resting rule), which a rule with friction caps its tangential impulse by.
/// A pair's impact carries both masses (1 for spheres all alike). Semantics: a pair's changes
/// conserve momentum (m_i Δv_i + m_j Δv_j = 0), `lost` is the kinetic energy the impact took out (>= 0 up to rounding), and an
/// impact marked elastic loses none.
///
/// **ContactForceModel** (time-stepped soft spheres): forces per unit mass while spheres
/// overlap, through two kernels prepared once per force pass (the engine's hot loop calls them
/// on plain scalars; collision/contact_kernels.hpp has the spring-dashpot ones).
/// | expression                                     | result         | meaning                 |
/// |------------------------------------------------|----------------|-------------------------|
/// | `L::scalar_type`                               | S              | float or double         |
/// | `L::has_shear`                                 | bool           | tangential forces (and  |
/// |                                                |                | torques) exist          |
/// | `l.contact_time()`                             | S              | shortest binary contact |
/// |                                                |                | (dt = t_c / k)          |
/// | `l.step_limit(rotates)`                        | `StepLimit<S>` | largest stable dt, why  |
/// | `l.pair_kernel(σ)`                             | K              | the pair law, prepared  |
/// | `k.template apply<Rot, Diss>(d, r2, dv, w, o)` | —              | one pair into o         |
/// | `l.plate_kernel(σ)`                            | P              | the plate law, prepared |
/// | `p.template apply<Rot, Diss>(up, δ, v, w, u, o)` | —            | one sphere on a plate   |
/// | `l.pair_energy(δ)`, `l.plate_energy(δ)`        | S              | elastic energy stored   |
/// | `l.validate()`                                 | —              | throws ParameterError   |
/// Semantics: `o` is a ContactResult (force on sphere i per unit mass, j gets its negative;
/// angular acceleration of each; dissipated power when `Diss`); the normal points from j to i
/// (from the plate into the box); a pair's forces conserve momentum and never add energy.
///
/// A law with **contact history** (friction with a tangential spring,
/// collision/frictional_spring_dashpot.hpp) has, in place of the two kernels above, kernels
/// prepared for a step that read and update each contact's tangential displacement ξ:
/// | expression                                        | result | meaning                     |
/// |---------------------------------------------------|--------|-----------------------------|
/// | `l.pair_kernel(σ, dt)`                            | K      | the pair law for a step dt  |
/// | `k.template apply<Rot, Diss>(d, r2, dv, w, ξ, o)` | —      | ξ: 3 scalars of the pair    |
/// | `l.plate_kernel(σ, dt)`                           | P      | the plate law likewise      |
/// | `p.template apply<Rot, Diss>(up, δ, v, w, u, ξ, o)` | —    | ξ: 2 scalars (x, y)         |
/// | `L::needs_spin` (optional)                        | bool   | the engine refuses a store  |
/// |                                                   |        | without spin                |
/// The engine keeps ξ per contact, zero when a contact begins, and passes dt = 0 for a force
/// evaluation that is not a step's (ξ then stays as it is).

#include <concepts>

#include "granlayer/collision/contact_kernels.hpp"
#include "granlayer/collision/impact.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

template <class R>
concept ImpulsiveCollision =
    requires(const R r, PairImpact<typename R::scalar_type, sphere_state_t<R>> pair,
             PlateImpact<typename R::scalar_type, sphere_state_t<R>> plate) {
      typename R::scalar_type;
      { r.pair(pair) } -> std::convertible_to<PairChange<typename R::scalar_type>>;
      { r.plate(plate) } -> std::convertible_to<PlateChange<typename R::scalar_type>>;
      r.validate();
    };

namespace detail {
template <class K, class S>
concept PairKernelOf = requires(const K k, const S* d, S r2, const S* dv, const S* w,
                                ContactResult<S>& out) {
  k.template apply<false, false>(d, r2, dv, w, out);
  k.template apply<true, true>(d, r2, dv, w, out);
};
template <class P, class S>
concept PlateKernelOf = requires(const P p, S up, S overlap, const S* v, const S* w, S speed,
                                 ContactResult<S>& out) {
  p.template apply<false, false>(up, overlap, v, w, speed, out);
  p.template apply<true, true>(up, overlap, v, w, speed, out);
};
template <class K, class S>
concept HistoryPairKernelOf = requires(const K k, const S* d, S r2, const S* dv, const S* w,
                                       S* history, ContactResult<S>& out) {
  k.template apply<false, false>(d, r2, dv, w, history, out);
  k.template apply<true, true>(d, r2, dv, w, history, out);
};
template <class P, class S>
concept HistoryPlateKernelOf = requires(const P p, S up, S overlap, const S* v, const S* w,
                                        S speed, S* history, ContactResult<S>& out) {
  p.template apply<false, false>(up, overlap, v, w, speed, history, out);
  p.template apply<true, true>(up, overlap, v, w, speed, history, out);
};
// What every contact law has, kernels aside.
template <class L>
concept ContactLawBasics = requires(const L l, typename L::scalar_type x, bool rotates) {
  typename L::scalar_type;
  { L::has_shear } -> std::convertible_to<bool>;
  { l.contact_time() } -> std::convertible_to<typename L::scalar_type>;
  { l.step_limit(rotates) } -> std::convertible_to<StepLimit<typename L::scalar_type>>;
  { l.pair_energy(x) } -> std::convertible_to<typename L::scalar_type>;
  { l.plate_energy(x) } -> std::convertible_to<typename L::scalar_type>;
  l.validate();
};
template <class L>
concept MemorylessKernels = requires(const L l, typename L::scalar_type x) {
  { l.pair_kernel(x) } -> PairKernelOf<typename L::scalar_type>;
  { l.plate_kernel(x) } -> PlateKernelOf<typename L::scalar_type>;
};
template <class L>
concept HistoryKernels = requires(const L l, typename L::scalar_type x) {
  { l.pair_kernel(x, x) } -> HistoryPairKernelOf<typename L::scalar_type>;
  { l.plate_kernel(x, x) } -> HistoryPlateKernelOf<typename L::scalar_type>;
};
/// Whether a law's contacts need the spheres to spin (its optional `needs_spin`).
template <class L>
inline constexpr bool needs_spin = requires { requires L::needs_spin; };
}  // namespace detail

template <class L>
concept ContactForceModel =
    detail::ContactLawBasics<L> && (detail::MemorylessKernels<L> || detail::HistoryKernels<L>);

/// A contact law whose contacts have history: the engine keeps ξ for it (table above).
template <class L>
concept RemembersContacts = ContactForceModel<L> && detail::HistoryKernels<L>;

/// Either kind of collision model.
template <class C>
concept CollisionModel = ImpulsiveCollision<C> || ContactForceModel<C>;

}  // namespace granlayer
