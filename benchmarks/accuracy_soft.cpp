// What the soft-sphere engine's time step and precision buy, and what they cost: one CSV row per
// (precision, k = t_c/dt), the data of docs/accuracy.md (scripts/accuracy runs it).
//
// Each row measures, at that k and in that floating-point type:
//  - a head-on binary collision at 0.2 m/s against the closed forms of the linear spring-dashpot
//    (collision/restitution.hpp): restitution error and contact-time error;
//  - an elastic gas (γ = 0 everywhere, spinning spheres, still plates): the RMS relative error
//    of the conserved energy over 0.02 s;
//  - the paper's vibrated layer at its areal density in a smaller box (N = 500, L = 22σ,
//    Γ = 3, 60 Hz, 1 s settled, 8 s sampled): the steady horizontal temperature,
//    block-averaged, and the wall-clock cost of a particle-step over the sampled part.
// Options: --quick (two k, shorter runs: the smoke test), --k LIST (comma-separated).
#include <granlayer/granlayer.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

using namespace granlayer;

namespace {

constexpr double sigma = 1.19063e-3;  // the paper's diameter; SI units throughout

template <class S>
struct Free : SoftSpherePolicies<S> {
  using plates = StillPlates<S>;
  using body_force = NoGravity;
};
template <class S>
struct Paper : SoftSpherePolicies<S> {};

template <class S>
Slab<S> square_slab(double side) {
  return {.lx = S(side * sigma), .ly = S(side * sigma), .height = S(1.75 * sigma), .diameter = S(sigma)};
}

struct CollisionError {
  double restitution = 0;    // e − e_exact
  double contact_time = 0;   // t_c / t_c,exact − 1
};

// Two spheres start touching and approach head-on at 0.2 m/s; the contact ends when the gap
// opens, located between steps by linear interpolation of the gap.
template <class S>
CollisionError head_on(double k) {
  RoughSphereStore<S> pair(2);
  pair.positions() << S(3.5 * sigma), S(4.5 * sigma), S(4 * sigma), S(4 * sigma), S(0.875 * sigma),
      S(0.875 * sigma);
  pair.velocities().row(0) << S(0.1), S(-0.1);
  const auto law = SpringDashpot<S>::paper();
  TimeSteppedEngine<Free<S>> engine(
      {.geometry = square_slab<S>(8), .particles = pair, .collision = law,
       .options = {.steps_per_contact = S(k)}});
  const auto exact = SpringDashpot<double>::paper();
  const double e_exact = restitution(exact.sphere, ContactPartner::sphere);
  const double tc_exact = contact_time(exact.sphere, ContactPartner::sphere);
  double previous_gap = 0;
  for (long step = 1; step < 1000000; ++step) {
    engine.step();
    const auto& r = engine.particles().positions();
    const double gap = double((r.col(1) - r.col(0)).norm()) - sigma;
    if (gap > 0) {
      const auto& v = engine.particles().velocities();
      const double end = (double(step) - 1 - previous_gap / (gap - previous_gap)) * double(engine.dt());
      return {double(v(0, 1) - v(0, 0)) / 0.2 - e_exact, end / tc_exact - 1};
    }
    previous_gap = gap;
  }
  throw RuntimeError("accuracy_soft: the pair never separated");
}

// RMS relative error of the total energy of a 300-sphere elastic gas, sampled ten times per
// contact time over `duration`.
template <class S>
double elastic_gas_error(double k, double duration) {
  const Slab<S> slab = square_slab<S>(17);
  Random random(5);
  RoughSphereStore<S> store(300);
  store.positions() = lattice_placement(slab, 300, random);
  thermal_velocities(store.velocities(), 1e-2, random);
  for (Index i = 0; i < store.size(); ++i) {
    for (int a = 0; a < 3; ++a) store.angular_velocities()(a, i) = S(100 * random.normal());
  }
  auto law = SpringDashpot<S>::paper();
  law.sphere.damping = law.plate.damping = law.shear = law.plate_shear = S(0);
  // The hot gas reaches 0.10–0.12 σ; without damping the linear spring conserves energy at
  // any depth, so the overlap limit is raised rather than the gas cooled.
  TimeSteppedEngine<Free<S>> engine(
      {.geometry = slab,
       .particles = store,
       .collision = law,
       .options = {.steps_per_contact = S(k), .overlap_limit = S(0.3)}});
  const auto energy = [&] {
    return double(engine.kinetic_energy()) + double(engine.pair_elastic_energy()) +
           double(engine.plate_elastic_energy());
  };
  const double start = energy();
  const Index every = std::max<Index>(1, Index(k / 10));
  const Index steps = engine.steps_for(S(duration));
  double squares = 0;
  Index samples = 0;
  for (Index s = 0; s < steps; s += every) {
    engine.run(every);
    const double error = energy() / start - 1;
    squares += error * error;
    ++samples;
  }
  return std::sqrt(squares / double(std::max<Index>(samples, 1)));
}

struct Steady {
  double temperature_horizontal = 0;  // m²/s²
  double error = 0;                   // block-averaged standard error
  double ns_per_particle_step = 0;
};

// The vibrated layer: settle, then sample T_h every 5 ms over `duration`.
template <class S>
Steady vibrated_layer(double k, double settle, double duration) {
  constexpr Index n = 500;
  const Slab<S> slab = square_slab<S>(22);
  Random random(7);
  RoughSphereStore<S> store(n);
  store.positions() = lattice_placement(slab, n, random);
  thermal_velocities(store.velocities(), 1e-4, random);
  TimeSteppedEngine<Paper<S>> engine(
      {.geometry = slab,
       .particles = store,
       .collision = SpringDashpot<S>::paper(),
       .options = {.steps_per_contact = S(k)},
       .plates = VibratedPlates<S>::from_acceleration(S(3.0), S(60.0), S(9.80))});
  engine.run_for(S(settle));
  BlockAverage samples;
  const Index every = std::max<Index>(1, engine.steps_for(S(0.005)));
  const Index chunks = std::max<Index>(1, engine.steps_for(S(duration)) / every);
  const auto clock = std::chrono::steady_clock::now();
  for (Index c = 0; c < chunks; ++c) {
    engine.run(every);
    samples.add(granular_temperature(engine.particles().velocities()).horizontal);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock).count();
  return {samples.mean(), samples.standard_error(), seconds * 1e9 / double(chunks * every * n)};
}

template <class S>
void row(const char* precision, double k, bool quick) {
  const CollisionError c = head_on<S>(k);
  const double gas = elastic_gas_error<S>(k, quick ? 0.002 : 0.02);
  const Steady layer = vibrated_layer<S>(k, quick ? 0.02 : 1.0, quick ? 0.02 : 8.0);
  const double dt = double(contact_time(SpringDashpot<double>::paper().sphere, ContactPartner::sphere)) / k;
  std::printf("%s,%g,%.6g,%.6e,%.6e,%.6e,%.8g,%.4g,%.4g\n", precision, k, dt * 1e6, c.restitution,
              c.contact_time, gas, layer.temperature_horizontal, layer.error,
              layer.ns_per_particle_step);
  std::fflush(stdout);
}

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> values;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    std::size_t used = 0;
    const double k = std::stod(item, &used);
    if (used != item.size() || !(k >= 2)) {
      throw ParameterError("k", "accuracy_soft: --k takes numbers >= 2, got '" + item + "'");
    }
    values.push_back(k);
  }
  return values;
}

}  // namespace

int main(int argc, char** argv) try {
  bool quick = false;
  std::vector<double> ks{10, 15, 20, 30, 50, 70, 100, 140, 200};
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--quick") {
      quick = true;
      ks = {20, 50};
    } else if (arg == "--k" && a + 1 < argc) {
      ks = parse_list(argv[++a]);
    } else {
      std::fprintf(stderr, "usage: accuracy_soft [--quick] [--k K1,K2,...]\n");
      return 2;
    }
  }
  std::printf("precision,k,dt_us,restitution_error,contact_time_error,elastic_energy_rms_error,"
              "temperature_horizontal,temperature_horizontal_error,ns_per_particle_step\n");
  for (const double k : ks) {
    row<double>("double", k, quick);
    row<float>("float", k, quick);
  }
  return 0;
} catch (const std::exception& error) {
  std::fprintf(stderr, "%s\n", error.what());
  return 1;
}
