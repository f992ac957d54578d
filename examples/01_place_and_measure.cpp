// Tutorial 1: build the paper's slab, fill it two ways, and measure square order.
//
// The reference paper studies spheres between plates 1.75σ apart, periodic in x and y with
// L = 40σ. Its density is ρ = N σ³ / (L² H). Below ρ ≈ 0.5 a random start is quick; at the
// densities where square order appears (ρ ≈ 0.75 and above) random insertion jams, and a
// layered crystal is the start instead.
#include <granlayer/granlayer.hpp>

#include <cstdio>

int main() {
  using namespace granlayer;
  Random random(2009);  // one generator for the run: same seed, same output

  const Slab<> slab{.lx = 40, .ly = 40, .height = 1.75};
  const ClosePacking packed = slab_close_packing(slab.height / slab.diameter);
  std::printf("slab %.0f x %.0f x %.2f sigma; close packing rho = %.4f (%s)\n", slab.lx, slab.ly,
              slab.height, packed.density, packed.structure.c_str());

  // A gas: random non-overlapping placement.
  const Index n_gas = number_for_density(slab, 0.30);
  const Matrix3X<double> gas = random_placement(slab, n_gas, random);
  const Psi8 gas_order = measure_psi8(slab, gas);
  std::printf("random start : N = %5td  rho = %.4f  Psi8 = %.4f  <|psi8_i|> = %.3f\n", n_gas,
              density_of(slab, n_gas), gas_order.global, gas_order.mean_magnitude);

  // Near coexistence: the two-layer square crystal, with the surplus sites left empty.
  const Index n_dense = number_for_density(slab, 0.768);
  const Matrix3X<double> crystal = lattice_placement(slab, n_dense, random);
  const Psi8 crystal_order = measure_psi8(slab, crystal);
  std::printf("lattice start: N = %5td  rho = %.4f  Psi8 = %.4f  <|psi8_i|> = %.3f\n", n_dense,
              density_of(slab, n_dense), crystal_order.global, crystal_order.mean_magnitude);
  return 0;
}
