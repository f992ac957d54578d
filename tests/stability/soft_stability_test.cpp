// The time-stepped soft-sphere engine in its hard cases: time steps at the edge of the
// integrator's stability, impacts that drive contacts deep, a stack that must stay at rest.
// References: the linear stability of the leapfrog form of velocity Verlet, redone below for
// the engine's scheme (dashpots on half-step velocities); the closed-form damped oscillator of
// collision/restitution.hpp; statics of a square bilayer. Settings refused by name (skin,
// threads, a step above the limit by steps_per_contact) are in tests/physics/soft_sphere_test.cpp.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "granlayer/collision/restitution.hpp"
#include "granlayer/collision/spring_dashpot.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "support/soft_scenes.hpp"
#include "granlayer/forcing/gravity.hpp"
#include "granlayer/forcing/vibrated_plates.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"

using namespace granlayer;
using namespace granlayer::testing;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double sigma = 1.19063e-3;  // the paper's diameter (m)
constexpr double g = 9.80;            // Gravity<>'s default (m/s²)

Slab<> square_slab(double side) {
  return {.lx = side * sigma, .ly = side * sigma, .height = 1.75 * sigma, .diameter = sigma};
}

// Spacing between adjacent doubles at x: the rounding unit of a stored position.
double ulp(double x) { return std::nextafter(x, 2 * x) - x; }

// Smooth contacts that report a contact time of the test's choosing, so that dt = t_c/k can be
// put anywhere against the stability limit. With its true contact time t_c = π/ω an elastic
// contact cannot get there: k >= 2 keeps dt <= (π/4)(2/ω).
struct ChosenStep : SmoothSpringDashpot<> {
  double reported = 1e-3;  // s
  [[nodiscard]] double contact_time() const { return reported; }
};

// Spheres without spin on a still plate under gravity.
template <class Contact>
struct Resting : SoftSpherePolicies<> {
  using store = SoftSphereStore<>;
  using collision = Contact;
  using plates = StillPlates<>;
};
// Rough spinning spheres on a still plate under gravity (the paper's contacts).
struct RoughResting : SoftSpherePolicies<> {
  using plates = StillPlates<>;
};

// One step of the engine's scheme on δ'' = −ω² δ − λ δ' (the leapfrog form: the dashpot sees
// v_{n−1/2}) maps (δ_n, v_{n−1/2}) to (δ_{n+1}, v_{n+1/2}) by
//   [[1 − (ωh)², h(1 − λh)], [−ω² h, 1 − λh]].
// Its spectral radius, from the eigenvalues of that matrix (not from the engine's closed form).
double spectral_radius(double omega, double rate, double h) {
  const double a = 1 - omega * omega * h * h;
  const double b = h * (1 - rate * h);
  const double c = -omega * omega * h;
  const double d = 1 - rate * h;
  const std::complex<double> half_trace = (a + d) / 2;
  const std::complex<double> root = std::sqrt(half_trace * half_trace - (a * d - b * c));
  return std::max(std::abs(half_trace + root), std::abs(half_trace - root));
}

// The closed form the engine uses: (ωh)² + 2λh < 4.
double stable_step(double omega, double rate) {
  return 4 / (rate + std::sqrt(rate * rate + 4 * omega * omega));
}

template <class Policies, class Store, class Contact>
bool refused_as_unstable(const Store& store, const Slab<>& slab, const Contact& law, double k) {
  try {
    TimeSteppedEngine<Policies> engine({.geometry = slab,
                                        .particles = store,
                                        .collision = law,
                                        .options = {.steps_per_contact = k}});
    return false;
  } catch (const ParameterError& error) {
    CHECK(error.parameter() == "steps_per_contact");
    CHECK_THAT(std::string(error.what()), Contains("stability limit"));
    return true;
  }
}

}  // namespace

TEST_CASE("An elastic contact just under the stability limit keeps Verlet's shadow energy") {
  // A plate contact under gravity never opens when the swing stays below the static overlap
  // g/Y_w, so each sphere is an exact harmonic oscillator about z_s = σ/2 − g/Y_w with
  // ω² = Y_w, stepped at h = 0.98 · 2/ω. On it velocity Verlet conserves exactly
  //   H̃ = v²/2 + β ω² x²/2,  β = 1 − (ωh)²/4,  x = z − z_s, v at full steps,
  // (the step matrix [[1 − (ωh)²/2, h], [−ω²h β, 1 − (ωh)²/2]] has determinant 1 and keeps
  // this form), positive definite iff ωh < 2. The true energy E = v²/2 + ω² x²/2 is then
  // bounded but swings widely: H̃ <= E <= H̃/β, and the upper end is reached where |x| is
  // largest. Y = Y_w/2 makes the pair's binary limit the same, and 2 sphere spacings keep the
  // spheres apart.
  const double young_wall = 1e7;
  const double omega = std::sqrt(young_wall);
  const double fraction = 0.98;
  const double h = fraction * 2 / omega;
  const double beta = 1 - fraction * fraction;  // 0.0396: E swings by a factor 25
  const double sink = g / young_wall;           // static overlap
  const double rest = 0.5 * sigma - sink;
  ChosenStep law;
  law.sphere = {.young = young_wall / 2, .damping = 0};
  law.plate = {.young = young_wall, .damping = 0};
  law.reported = 2 * h;  // with k = 2
  SoftSphereStore<> store(16);
  // The swing is |x| <= u/(ω √β); half the static overlap keeps every contact closed.
  const double top_speed = 0.5 * omega * std::sqrt(beta) * sink;
  for (Index i = 0; i < 16; ++i) {
    store.positions().col(i) << double(2 * (i % 4) + 1) * sigma, double(2 * (i / 4) + 1) * sigma,
        rest;
    store.velocities().col(i) << 0, 0, top_speed * double(i + 1) / 16;
  }
  TimeSteppedEngine<Resting<ChosenStep>> engine({.geometry = square_slab(8),
                                                 .particles = store,
                                                 .collision = law,
                                                 .options = {.steps_per_contact = 2.0}});
  REQUIRE_THAT(engine.dt(), WithinRel(h, 1e-14));
  std::vector<double> start(16), top(16, 0.0), bottom(16, std::numeric_limits<double>::max()),
      shadow_drift(16, 0.0);
  const auto energies = [&](Index i) {
    const double x = engine.particles().positions()(2, i) - rest;
    const double v = engine.particles().velocities()(2, i);
    return std::array<double, 2>{v * v / 2 + omega * omega * x * x / 2,
                                 v * v / 2 + beta * omega * omega * x * x / 2};
  };
  for (Index i = 0; i < 16; ++i) start[std::size_t(i)] = energies(i)[1];
  const int steps = 20000;
  bool closed = true;
  for (int s = 0; s < steps; ++s) {
    engine.run(1);
    for (Index i = 0; i < 16; ++i) {
      const auto [energy, shadow] = energies(i);
      const std::size_t k = std::size_t(i);
      top[k] = std::max(top[k], energy / start[k]);
      bottom[k] = std::min(bottom[k], energy / start[k]);
      shadow_drift[k] = std::max(shadow_drift[k], std::abs(shadow / start[k] - 1));
      closed = closed && engine.particles().positions()(2, i) < 0.5 * sigma;
    }
  }
  REQUIRE(engine.particles().positions().allFinite());
  REQUIRE(closed);  // the contacts never opened: the oscillators stayed linear
  for (Index i = 0; i < 16; ++i) {
    const std::size_t k = std::size_t(i);
    // Rounding: each drift rounds z to half an ulp ε, which moves H̃ by at most 2ε/A relative
    // (A = u/(ω√β) the swing); over n steps, even all in one direction, n · 2ε/A.
    const double swing = top_speed * double(i + 1) / 16 / (omega * std::sqrt(beta));
    const double rounding = steps * ulp(rest) / swing;
    CAPTURE(i, rounding, shadow_drift[k], top[k] * beta);
    CHECK(shadow_drift[k] < rounding);
    CHECK(bottom[k] > 1 - rounding);
    CHECK(top[k] < (1 + rounding) / beta);
    // The phase turns by acos(1 − 2 · 0.98²) = 2.74 rad a step, an irrational share of a
    // turn: 20000 steps come within 1e-3 of the largest swing (a phase gap of 0.05 rad).
    CHECK(top[k] > (1 - 1e-3) / beta);
  }
}

TEST_CASE("A step just above the elastic stability limit is refused") {
  // Both ways the limit is set, each at ω₀² = max(2Y, Y_w) = 2e7: by the pair and by the plate.
  SoftSphereStore<> store(1);
  store.positions().col(0) << 4 * sigma, 4 * sigma, 0.875 * sigma;
  for (const auto [young, young_wall] : {std::array{1e7, 1e7}, std::array{2.5e6, 2e7}}) {
    ChosenStep law;
    law.sphere = {.young = young, .damping = 0};
    law.plate = {.young = young_wall, .damping = 0};
    const double limit = 2 / std::sqrt(2e7);
    CAPTURE(young, young_wall);
    law.reported = 2 * 0.995 * limit;
    CHECK_FALSE(refused_as_unstable<Resting<ChosenStep>>(store, square_slab(8), law, 2.0));
    law.reported = 2 * 1.005 * limit;
    CHECK(refused_as_unstable<Resting<ChosenStep>>(store, square_slab(8), law, 2.0));
  }
}

TEST_CASE("A contact near critical damping just under its stability limit decays as the scheme") {
  // Damping lowers the limit: the matrix of spectral_radius has determinant 1 − λh and trace
  // 2 − (ωh)² − λh, and its eigenvalues leave the unit circle (one through −1) when
  // (ωh)² + 2λh = 4. At ζ = 0.9 that is ωh = 0.89, far below the undamped 2, yet the contact
  // lasts 7.2/ω: a step of 0.97 of the damped limit is ωh = 0.86. A resting sphere on such a
  // plate (the plate limit is the tightest: the pair is soft and elastic) is displaced by a
  // quarter of its static overlap; the displacement must then shrink by the spectral radius
  // each step, alternating in sign (the eigenvalues are −0.91 and 0.61).
  const double young_wall = 1e7;
  const double omega = std::sqrt(young_wall);
  const double rate = 2 * 0.9 * omega;  // λ = γ_w = 2ζω
  const double limit = stable_step(omega, rate);
  const double rho = spectral_radius(omega, rate, 0.97 * limit);
  REQUIRE(rho < 1);
  REQUIRE(spectral_radius(omega, rate, 1.01 * limit) > 1);  // the closed form is the edge
  REQUIRE(omega * 1.01 * limit < 1);  // and far inside the undamped 2/ω: once accepted
  const SmoothSpringDashpot<> law{.sphere = {.young = 2.5e6, .damping = 0},
                                  .plate = {.young = young_wall, .damping = rate}};
  const double tc = law.contact_time();
  const double sink = g / young_wall;
  const double rest = 0.5 * sigma - sink;
  SoftSphereStore<> store(1);
  store.positions().col(0) << 4 * sigma, 4 * sigma, rest + sink / 4;
  CHECK(refused_as_unstable<Resting<SmoothSpringDashpot<>>>(store, square_slab(8), law,
                                                            tc / (1.01 * limit)));
  TimeSteppedEngine<Resting<SmoothSpringDashpot<>>> engine(
      {.geometry = square_slab(8),
       .particles = store,
       .collision = law,
       .options = {.steps_per_contact = tc / (0.97 * limit)}});
  REQUIRE_THAT(engine.dt(), WithinRel(0.97 * limit, 1e-12));
  const auto displacement = [&] { return engine.particles().positions()(2, 0) - rest; };
  double largest = 0;
  double before = 0;
  for (int s = 1; s <= 120; ++s) {
    engine.run(1);
    largest = std::max(largest, std::abs(displacement()));
    if (s == 80) before = displacement();
  }
  const double after = displacement();
  CHECK(largest < sink);  // the contact never opened
  CHECK(after * before > 0);  // an even number of sign changes
  // After 80 steps the other eigenvalue's share is down by (0.61/0.91)^80 = 1e-14; at the end
  // the displacement (3e-12 m) is still 3e7 ulps of z, and the contracting step does not add
  // up rounding: a match to 1e-6 is safe.
  CHECK_THAT(std::abs(after / before), WithinRel(std::pow(rho, 40), 1e-6));
}

TEST_CASE("Slip at a plate just under its stability limit decays as the scheme") {
  // A sphere sliding on a plate: the slip s = v_x − (σ/2) ω_y feels −γ_sw s on v_x and
  // (5/σ) γ_sw s on ω_y (I = m σ²/10), so s' = −3.5 γ_sw s, stepped with the half-step slip:
  // s ← (1 − 3.5 γ_sw h) s, stable iff h < 2/(3.5 γ_sw). At 0.97 of that the factor is −0.94.
  // (The angular momentum about the contact point, which the shear conserves, is the part of
  // the motion s leaves out.) The normal contact rests elastic and closed under gravity.
  auto law = SpringDashpot<>::paper();
  law.sphere.damping = law.plate.damping = 0;
  law.shear = 0;
  law.plate_shear = 4000;  // 1/s
  const double limit = 2 / (3.5 * law.plate_shear);
  const double tc = law.contact_time();
  RoughSphereStore<> store(1);
  store.positions().col(0) << 4 * sigma, 4 * sigma, 0.5 * sigma - g / law.plate.young;
  store.velocities().col(0) << 1e-3, 0, 0;
  CHECK(refused_as_unstable<RoughResting>(store, square_slab(8), law, tc / (1.01 * limit)));
  TimeSteppedEngine<RoughResting> engine({.geometry = square_slab(8),
                                          .particles = store,
                                          .collision = law,
                                          .options = {.steps_per_contact = tc / (0.97 * limit)}});
  const auto slip = [&] {
    return engine.particles().velocities()(0, 0) -
           0.5 * sigma * engine.particles().angular_velocities()(1, 0);
  };
  // The start is special: its first half kick damps with the starting slip itself,
  // (1 − 3.5 γ_sw h/2). From then on each full step is one factor of the recursion.
  engine.run(1);
  const double before = slip();
  engine.run(30);
  // Linear and exact in the scheme: only rounding (1e-16 a step, ~1e-14 relative after the
  // decay by 0.94^30 = 0.16) separates the two.
  CHECK_THAT(slip() / before, WithinRel(std::pow(1 - 3.5 * law.plate_shear * engine.dt(), 30),
                                        1e-12));
}

TEST_CASE("Slip between two spheres just under its stability limit decays at 7 γ_s") {
  // Between two spheres the slip s (contact point velocity, tangential) feels −γ_s s on each
  // sphere (2γ_s on the relative velocity) and spins both by (5/σ) γ_s s (5γ_s more on s):
  // s' = −7γ_s s, stable iff h < 2/(7γ_s). The shear conserves dv_y + (σ/5)(ω_i + ω_j)_z;
  // starting with that at zero, the pair comes to rest instead of rolling on. What the
  // linear recursion leaves out is the turn of the normal as the spheres slide, θ ~ v h/σ
  // = 1e-6 rad at v = 1e-5 m/s. It enters at O(θ²) of the slip, 1e3 times that for the slip
  // watched, which the start's half kick (below) leaves at (1 − 7γ_s h/2)² = 1e-3 of the
  // velocities: ~1e-9 (5e-9 measured; it grows as v²). And it tilts the spring's push Y δ
  // into the slip: a share that grows as δ, 1e-9 at the 1e-7 σ overlap of this soft pair
  // (Y = 1e3: a contact 0.07 s long). A match to 1e-7.
  auto law = SpringDashpot<>::paper();
  law.sphere = {.young = 1e3, .damping = 0};
  law.plate = {.young = 1e3, .damping = 0};
  law.shear = 2000;
  law.plate_shear = 0;
  const double limit = 2 / (7 * law.shear);
  const double tc = law.contact_time();
  RoughSphereStore<> store(2);
  store.positions().col(0) << 3.5 * sigma, 4 * sigma, 0.875 * sigma;
  store.positions().col(1) << (4.5 - 1e-7) * sigma, 4 * sigma, 0.875 * sigma;
  const double slide = 1e-5;  // m/s, each sphere
  store.velocities().col(0) << 0, slide, 0;
  store.velocities().col(1) << 0, -slide, 0;
  const double spin = -5 / sigma * slide;  // each: (σ/5)(2 spin) = −2 slide
  store.angular_velocities().col(0) << 0, 0, spin;
  store.angular_velocities().col(1) << 0, 0, spin;
  CHECK(refused_as_unstable<Free>(store, square_slab(8), law, tc / (1.01 * limit)));
  TimeSteppedEngine<Free> engine({.geometry = square_slab(8),
                                  .particles = store,
                                  .collision = law,
                                  .options = {.steps_per_contact = tc / (0.97 * limit)}});
  const auto slip = [&] {
    const auto& r = engine.particles().positions();
    const auto& v = engine.particles().velocities();
    const auto& w = engine.particles().angular_velocities();
    const Vec3<double> n = (r.col(0) - r.col(1)).normalized();
    const Vec3<double> spins = w.col(0) + w.col(1);
    const Vec3<double> contact = v.col(0) - v.col(1) - 0.5 * sigma * spins.cross(n);
    return (contact - contact.dot(n) * n).y();
  };
  engine.run(1);  // past the start's half kick (see the plate case)
  const double before = slip();
  engine.run(12);
  CHECK_THAT(slip() / before,
             WithinRel(std::pow(1 - 7 * law.shear * engine.dt(), 12), 1e-7));
}

namespace {

// Overlap at the deepest point of a head-on pair collision that starts at contact with closing
// speed v: δ'' + 2γ δ' + 2Y δ = 0 gives δ = (v/ω_d) e^{−γt} sin(ω_d t), ω_d² = 2Y − γ²,
// deepest at tan(ω_d t*) = ω_d/γ, where sin(ω_d t*) = ω_d/ω: δ_max = (v/ω) e^{−γ t*}.
struct Deepest {
  double overlap;  // m
  double time;     // s
};
Deepest deepest_pair_overlap(const NormalContact<>& law, double speed) {
  const double omega = std::sqrt(2 * law.young);
  const double damped = std::sqrt(2 * law.young - law.damping * law.damping);
  const double t = std::atan2(damped, law.damping) / damped;
  return {speed / omega * std::exp(-law.damping * t), t};
}

// Two spheres start touching at mid-height and close head-on at `speed`.
RoughSphereStore<> head_on(double speed) {
  RoughSphereStore<> store(2);
  store.positions().col(0) << 3.5 * sigma, 4 * sigma, 0.875 * sigma;
  store.positions().col(1) << 4.5 * sigma, 4 * sigma, 0.875 * sigma;
  store.velocities().col(0) << speed / 2, 0, 0;
  store.velocities().col(1) << -speed / 2, 0, 0;
  return store;
}

// The closing speed that drives the paper's pair to `fraction` of σ.
double speed_for(double fraction) {
  const auto law = SpringDashpot<>::paper().sphere;
  return fraction * sigma / deepest_pair_overlap(law, 1.0).overlap;
}

}  // namespace

TEST_CASE("A head-on impact at moderate speed records the analytic deepest overlap") {
  // 5 % of σ needs 0.29 m/s with the paper's contacts (ω = √(2Y) = 4472/s, δ_max ≈ v/ω ·
  // e^{−γ t*}). The record is the overlap at the deepest step; it differs from δ_max by
  //  - sampling: the peak lies within h/2 of a step, where δ'' = −ω² δ_max: at most
  //    (ωh)²/8 = 4.9e-4 below;
  //  - Verlet's amplitude: the shadow energy puts the turning point (ωh)²/8 higher;
  //  - the dashpot's half-step lag: λ v(t − h/2) ≈ λ v + (λh/2)(ω² δ + λ v) stiffens the
  //    spring and the damping by (1 + λh/2), λ = 2γ: δ_max falls by (λh/4)(1 + 2γ t*)
  //    = 1.6e-3.
  // In all within (λh/4)(1 + 2γ t*) + (ωh)²/4 = 2.6e-3 relative.
  const auto law = SpringDashpot<>::paper();
  const double speed = speed_for(0.05);
  TimeSteppedEngine<Free> engine(
      {.geometry = square_slab(8), .particles = head_on(speed), .collision = law});
  engine.run_for(2 * law.contact_time());
  const OverlapRecord<double>& record = engine.largest_overlap();
  const Deepest exact = deepest_pair_overlap(law.sphere, speed);
  const double h = engine.dt();
  const double omega = std::sqrt(2 * law.sphere.young);
  const double lambda = 2 * law.sphere.damping;
  const double tolerance = lambda * h / 4 * (1 + 2 * law.sphere.damping * exact.time) +
                           omega * omega * h * h / 4;
  CHECK(record.plate == -1);
  CHECK(record.sphere == 0);
  CHECK(record.other == 1);
  CHECK_THAT(record.depth, WithinRel(exact.overlap / sigma, tolerance));
  CHECK_THAT(record.depth, WithinAbs(0.05, 0.05 * tolerance));
  // At a step, within half a step of the peak, plus the lag's shift of the phase (< h/2).
  CHECK_THAT(record.time, WithinAbs(exact.time, h));
  // The error is discretisation: the three terms give −1.6e-3 to −1.1e-3 at t_c/50 and
  // −0.8e-3 to −0.7e-3 at t_c/100 (the lag halves, the others quarter), so halving dt keeps
  // the sign and scales the error by 0.43 to 0.73.
  TimeSteppedEngine<Free> finer({.geometry = square_slab(8),
                                 .particles = head_on(speed),
                                 .collision = law,
                                 .options = {.steps_per_contact = 100}});
  finer.run_for(2 * law.contact_time());
  const double coarse_error = record.depth - exact.overlap / sigma;
  const double fine_error = finer.largest_overlap().depth - exact.overlap / sigma;
  CHECK(coarse_error < 0);
  CHECK(fine_error < 0);
  CHECK(fine_error / coarse_error > 0.35);
  CHECK(fine_error / coarse_error < 0.8);
}

TEST_CASE("A head-on impact deeper than the overlap limit stops the run, naming the pair") {
  // 20 % of σ (1.1 m/s): the run stops at the first step deeper than the default limit
  // (0.15), which the overlap passes by at most v h = 0.013 σ.
  const double limit = TimeStepOptions<>{}.overlap_limit;
  const auto law = SpringDashpot<>::paper();
  const double speed = speed_for(0.2);
  TimeSteppedEngine<Free> engine(
      {.geometry = square_slab(8), .particles = head_on(speed), .collision = law});
  try {
    engine.run_for(2 * law.contact_time());
    FAIL("a 20 % overlap ran on");
  } catch (const RuntimeError& error) {
    const std::string message = error.what();
    CHECK_THAT(message, Contains("spheres 0 and 1 overlap by 0.1"));
    CHECK_THAT(message, Contains("overlap_limit = 0.15"));
    CHECK_THAT(message, Contains("at t = "));
    CHECK_THAT(message, Contains("stiffness"));
    CHECK_THAT(message, Contains("impact speed"));
  }
  const OverlapRecord<double>& record = engine.largest_overlap();
  CHECK(record.depth > limit);
  CHECK(record.depth < limit + speed * engine.dt() / sigma);
  CHECK(record.other == 1);
  CHECK(record.time < deepest_pair_overlap(law.sphere, speed).time);
  // With the limit raised the same impact runs, and its depth is the analytic one (tolerance
  // of the moderate impact: every term scales with δ_max).
  TimeSteppedEngine<Free> allowed({.geometry = square_slab(8),
                                   .particles = head_on(speed),
                                   .collision = law,
                                   .options = {.overlap_limit = 0.3}});
  allowed.run_for(2 * law.contact_time());
  CHECK_THAT(allowed.largest_overlap().depth, WithinRel(0.2, 2.6e-3));
}

TEST_CASE("A sphere driven deep into a plate stops the run, naming the sphere and plate") {
  // A plate contact is softer than a pair's (reduced mass m, not m/2): ω = √Y_w. With the
  // plate's damping, δ_max = (v/ω) e^{−(γ/2) t*}; 1 m/s reaches about 0.25 σ.
  const auto law = SpringDashpot<>::paper();
  for (const int plate : {0, 1}) {
    SoftSphereStore<> store(1);
    const double up = plate == 0 ? 1.0 : -1.0;
    store.positions().col(0) << 4 * sigma, 4 * sigma, plate == 0 ? 0.5 * sigma : 1.25 * sigma;
    store.velocities().col(0) << 0, 0, -up * 1.0;
    const auto smooth = SmoothSpringDashpot<>::paper();
    TimeSteppedEngine<SmoothFree> engine(
        {.geometry = square_slab(8), .particles = store, .collision = smooth});
    CAPTURE(plate);
    try {
      engine.run_for(2 * law.contact_time());
      FAIL("a deep plate contact ran on");
    } catch (const RuntimeError& error) {
      CHECK_THAT(std::string(error.what()),
                 Contains(plate == 0 ? "sphere 0 overlaps the bottom plate by 0.1"
                                     : "sphere 0 overlaps the lid by 0.1"));
      CHECK_THAT(std::string(error.what()), Contains("wall_young"));
    }
    CHECK(engine.largest_overlap().plate == plate);
    CHECK(engine.largest_overlap().other == -1);
  }
}

TEST_CASE("A hot elastic gas keeps its energy, with an error bounded in time and O(dt²)") {
  // 600 rough spheres with γ = 0 everywhere (no shear either: the dynamics then conserve
  // energy exactly), fast and spinning, between still plates, for 0.05 s. The error has two
  // parts: Verlet's O(dt²) fluctuation while springs act, and the O(dt³) left by each contact's
  // end (the elastic pair collision of tests/physics/soft_sphere_test.cpp), which adds up as a
  // random walk. Which contacts are active at a sample is a matter of chance, so the RMS error
  // is averaged (geometrically) over four starts. The fastest collisions of this gas go past
  // 0.1 σ: the linear spring keeps energy at any depth, so the limit is raised, and the
  // deepest contact is checked to be a deep one indeed.
  const std::vector<double> ks{50.0, 100.0, 200.0};
  std::vector<double> log_rms(ks.size(), 0.0);
  double deepest = 0;
  for (const std::uint64_t seed : {1, 2, 3, 4}) {
    for (std::size_t level = 0; level < ks.size(); ++level) {
      const Slab<> slab = square_slab(24);
      Random random(seed);
      RoughSphereStore<> store(600);
      store.positions() = lattice_placement(slab, 600, random);
      thermal_velocities(store.velocities(), 1e-2, random);
      for (Index i = 0; i < store.size(); ++i) {
        store.angular_velocities().col(i) << 100 * random.normal(), 100 * random.normal(),
            100 * random.normal();
      }
      auto law = SpringDashpot<>::paper();
      law.sphere.damping = law.plate.damping = law.shear = law.plate_shear = 0;
      TimeSteppedEngine<Free> engine(
          {.geometry = slab,
           .particles = store,
           .collision = law,
           .options = {.steps_per_contact = ks[level], .overlap_limit = 0.2}});
      const auto energy = [&] {
        return engine.kinetic_energy() + engine.pair_elastic_energy() +
               engine.plate_elastic_energy();
      };
      const double start = energy();
      const Index steps = Index(0.05 / engine.dt());
      const Index every = Index(ks[level] / 10);  // ten samples per contact time
      double squares[2] = {0, 0};
      Index samples[2] = {0, 0};
      for (Index s = 0; s < steps; s += every) {
        engine.run(every);
        const double error = (energy() - start) / start;
        const int half = s < steps / 2 ? 0 : 1;
        squares[half] += error * error;
        ++samples[half];
      }
      const double first = std::sqrt(squares[0] / double(samples[0]));
      const double second = std::sqrt(squares[1] / double(samples[1]));
      // Bounded: no runaway between the two halves of the run (a random walk grows by √2).
      CHECK(second < 4 * first);
      if (level == 0) CHECK(std::max(first, second) < 1e-3);
      log_rms[level] += std::log(std::max(first, second)) / 4;
      deepest = std::max(deepest, engine.largest_overlap().depth);
    }
  }
  CHECK(deepest > 0.1);  // 0.12 with these seeds
  // Halving dt divides the error by 4 to 8: second order, with some of the third-order part.
  for (std::size_t k = 0; k + 1 < ks.size(); ++k) {
    const double order = (log_rms[k] - log_rms[k + 1]) / std::log(2.0);
    CHECK(order > 1.5);
    CHECK(order < 3.5);
  }
}

TEST_CASE("The deepest contact does not depend on the thread count") {
  // The threads' maxima are combined in thread order, first of equals kept: the same contact
  // as one thread finds, at the same step. 150 spheres of the vibrated layer, 0.1 s.
  const auto record_with = [](int threads) {
    const Slab<> slab = square_slab(16);
    Random random(21);
    RoughSphereStore<> store(150);
    store.positions() = lattice_placement(slab, 150, random);
    thermal_velocities(store.velocities(), 1e-4, random);
    TimeSteppedEngine<> engine({.geometry = slab,
                                .particles = store,
                                .collision = SpringDashpot<>::paper(),
                                .options = {.threads = threads},
                                .plates = VibratedPlates<>::from_acceleration(3.0, 60.0, g)});
#if defined(_OPENMP)
    REQUIRE(engine.threads() == threads);
#endif
    engine.run_for(0.1);
    return engine.largest_overlap();
  };
  const OverlapRecord<double> one = record_with(1);
  const OverlapRecord<double> two = record_with(2);
  REQUIRE(one.depth > 0.01);
  // Trajectories agree to rounding (tests/physics: "Results do not depend on the thread count").
  CHECK_THAT(two.depth, WithinRel(one.depth, 1e-9));
  CHECK_THAT(two.time, WithinRel(one.time, 1e-12));
  CHECK(two.sphere == one.sphere);
  CHECK(two.other == one.other);
  CHECK(two.plate == one.plate);
}

TEST_CASE("A starting state deeper than the overlap limit is refused as a parameter") {
  RoughSphereStore<> store = head_on(0);
  store.positions()(0, 1) = 4.3 * sigma;  // 0.2 σ into sphere 0
  try {
    TimeSteppedEngine<Free> engine(
        {.geometry = square_slab(8), .particles = store, .collision = SpringDashpot<>::paper()});
    FAIL("a 20 % starting overlap was accepted");
  } catch (const ParameterError& error) {
    CHECK(error.parameter() == "positions");
    CHECK_THAT(std::string(error.what()), Contains("spheres 0 and 1 overlap by 0.2"));
  }
  TimeSteppedEngine<Free> engine({.geometry = square_slab(8),
                                  .particles = store,
                                  .collision = SpringDashpot<>::paper(),
                                  .options = {.overlap_limit = 0.25}});
  CHECK_THAT(engine.largest_overlap().depth, WithinRel(0.2, 1e-12));
}

TEST_CASE("An overlap limit out of its range is refused by name") {
  const RoughSphereStore<> store = head_on(0);
  for (const double bad : {0.0, -0.1, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    CAPTURE(bad);
    try {
      TimeSteppedEngine<Free> engine({.geometry = square_slab(8),
                                      .particles = store,
                                      .collision = SpringDashpot<>::paper(),
                                      .options = {.overlap_limit = bad}});
      FAIL("accepted a bad overlap_limit");
    } catch (const ParameterError& error) {
      CHECK(error.parameter() == "overlap_limit");
      CHECK_THAT(std::string(error.what()), Contains("(0, 1]"));
    }
  }
  CHECK_NOTHROW(TimeSteppedEngine<Free>({.geometry = square_slab(8),
                                         .particles = store,
                                         .collision = SpringDashpot<>::paper(),
                                         .options = {.overlap_limit = 1.0}}));
}

TEST_CASE("A sphere pushed through a plate stops the run with the time and the sphere") {
  SoftSphereStore<> store(1);
  store.positions().col(0) << 4 * sigma, 4 * sigma, 0.875 * sigma;
  store.velocities().col(0) << 0, 0, -1e3;  // far beyond what the soft plate can stop
  const auto smooth = SmoothSpringDashpot<>::paper();
  TimeSteppedEngine<SmoothFree> engine(
      {.geometry = square_slab(8), .particles = store, .collision = smooth});
  try {
    engine.run(100);
    FAIL("the sphere went through the plate silently");
  } catch (const RuntimeError& error) {
    // Escaping is checked before the overlap: it is the graver fault.
    CHECK_THAT(std::string(error.what()), Contains("sphere 0 left the plates"));
  }
}

TEST_CASE("On several threads an escaping sphere is named by the user's number") {
  // The spheres are renumbered by cell inside the engine; the message must name the sphere
  // the user gave, here the 38th of a lattice of 150, pushed through the bottom plate.
  const Slab<> slab = square_slab(16);
  Random random(21);
  SoftSphereStore<> store(150);
  store.positions() = lattice_placement(slab, 150, random);
  store.velocities().col(37) << 0, 0, -1e3;
  const auto smooth = SmoothSpringDashpot<>::paper();
  for (const int threads : {1, 2}) {
    INFO("threads = " << threads);
    TimeSteppedEngine<SmoothFree> engine({.geometry = slab,
                                          .particles = store,
                                          .collision = smooth,
                                          .options = {.threads = threads}});
    try {
      engine.run(100);
      FAIL("the sphere went through the plate silently");
    } catch (const RuntimeError& error) {
      CHECK_THAT(std::string(error.what()), Contains("sphere 37 left the plates"));
    }
  }
}

TEST_CASE("A two-layer stack at rest under gravity stays at rest, with the static overlaps") {
  // The densest bilayer of the slab (2□, docs on close packing): a square layer at spacing σ on
  // the bottom plate and a second in its hollows, centres σ/√2 higher, so the top reaches
  // σ/2 + σ/√2 + σ/2 = 1.707 σ < 1.75 σ: no lid contact. Periodic 6 × 6 of each, still plates,
  // gravity, the paper's contacts. Statics: a top sphere rests on four bottom spheres along
  // normals of vertical share c = h/(σ − δ_t) (h the layers' height difference), so
  //   4 Y δ_t c = g,
  // and each bottom sphere carries its own weight and one top sphere's (it has four such
  // contacts): Y_w δ_w = 2g. The horizontal pushes cancel by symmetry and the in-layer
  // neighbours just touch.
  const int side = 6;
  const auto law = SpringDashpot<>::paper();
  RoughSphereStore<> store(2 * side * side);
  const double lift = sigma / std::numbers::sqrt2;
  for (int i = 0; i < side * side; ++i) {
    const double x = (i % side + 0.25) * sigma;
    const double y = (i / side + 0.25) * sigma;
    store.positions().col(i) << x, y, 0.5 * sigma;
    store.positions().col(side * side + i) << x + 0.5 * sigma, y + 0.5 * sigma,
        0.5 * sigma + lift;
  }
  TimeSteppedEngine<RoughResting> engine(
      {.geometry = square_slab(side), .particles = store, .collision = law});
  // The slowest mode, the whole column of two on the plate spring (mass 2m, damping mγ_w),
  // decays at γ_w/4 = 50/s: in 0.7 s by e^{−35} = 6e-16, from the start's fall (δ_w = 2e-6 m)
  // to 1e-21 m, below the rounding of a position (2e-19 m).
  engine.run_for(0.7);
  engine.reset_largest_overlap();
  const Matrix3X<double> settled = engine.particles().positions();
  const Index steps = engine.steps_for(0.1);
  double top_energy = 0;
  for (int block = 0; block < 10; ++block) {
    engine.run(steps / 10);
    top_energy = std::max(top_energy, engine.kinetic_energy());
  }
  const double elapsed = double(steps / 10 * 10) * engine.dt();

  // Rounding: a position is stored to ε = ulp(H)/2, so a contact force carries Y ε of
  // rounding, up to 9 contacts (the plate, 4 across, 4 in the layer): ε_a = 9 Y ε per unit
  // mass. Against the slowest damping, 50/s, that sustains at most |v| = ε_a/50 = 4e-13 m/s
  // per component, a kinetic energy of 3N of those squared; a position drifts at most |v|
  // per unit time. (Seen: 1e-14 m/s of rolling without slip, which nothing damps, too slow
  // to move a position by half an ulp in a step.)
  const double eps = ulp(1.75 * sigma) / 2;
  const double rounding_force = 9 * law.sphere.young * eps;
  const double rounding_speed = rounding_force / 50;
  CAPTURE(top_energy, rounding_speed);
  CHECK(top_energy < 3.0 * double(store.size()) * rounding_speed * rounding_speed / 2);
  const double drift = (engine.particles().positions() - settled).cwiseAbs().maxCoeff();
  CHECK(drift <= std::max(2 * eps, rounding_speed * elapsed));

  // Forces balance: the contacts hold every sphere up against g, to the rounding force.
  const auto& forces = engine.particles().forces();
  for (Index i = 0; i < store.size(); ++i) {
    CHECK_THAT(forces(0, i), WithinAbs(0.0, rounding_force));
    CHECK_THAT(forces(1, i), WithinAbs(0.0, rounding_force));
    CHECK_THAT(forces(2, i), WithinAbs(g, rounding_force));
  }

  // The static overlaps: 4 Y δ_t h/(σ − δ_t) = g with h² + σ²/2 = (σ − δ_t)², solved by
  // fixed point (contracting: δ_t/σ ≈ 3e-4).
  double across = 0;
  for (int k = 0; k < 50; ++k) {
    const double r = sigma - across;
    across = g * r / (4 * law.sphere.young * std::sqrt(r * r - sigma * sigma / 2));
  }
  const double wall = 2 * g / law.plate.young;
  // Overlaps are differences of positions near σ: rounding of a few ε out of δ ~ 3e-7 m is
  // 1e-12 relative; the small-angle statics (c = 1/√2) would be off by δ_t/σ = 3e-4.
  const auto& r = engine.particles().positions();
  for (Index i = 0; i < side * side; ++i) {
    CHECK_THAT(0.5 * sigma - r(2, i), WithinRel(wall, 1e-9));
    const Index above = side * side + i;
    const Vec3<double> d = r.col(above) - r.col(i);
    CHECK_THAT(sigma - d.norm(), WithinRel(across, 1e-9));
  }
  // The deepest contact at rest is the plate's (δ_w = 6 δ_t).
  CHECK(engine.largest_overlap().plate == 0);
  CHECK_THAT(engine.largest_overlap().depth, WithinRel(wall / sigma, 1e-9));
}
