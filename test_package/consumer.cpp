// Builds a slab, fills it, and checks Ψ8 of a random start is small: enough to prove the
// headers, the Eigen dependency and the compile features all reach a consumer.
#include <granlayer/granlayer.hpp>

#include <cstdio>

int main() {
  const auto slab = granlayer::square_slab_for_density<double>(500, 0.3);
  granlayer::Random random(7);
  const auto positions = granlayer::random_placement(slab, 500, random);
  const auto psi8 = granlayer::measure_psi8(slab, positions);
  std::printf("granlayer %d.%d.%d: N = %td, density = %.4f, Psi8 = %.4f\n",
              GRANLAYER_VERSION_MAJOR, GRANLAYER_VERSION_MINOR, GRANLAYER_VERSION_PATCH,
              positions.cols(), granlayer::density_of(slab, positions.cols()), psi8.global);
  return psi8.global < 0.5 ? 0 : 1;
}
