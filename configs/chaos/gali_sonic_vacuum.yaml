# The alignment-index study (docs/CHAOS.md, "GALI and SALI: the study") in the sonic vacuum:
# F = 0, a displacement u = 1, alpha = 2.  As configs/chaos/gali_displacement.yaml otherwise.
# Run by scripts/reproduce_chaos.sh.
model: hertz
chain: {N: 8000, alpha: 2.0, precompression: false}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 16, seed: 1}
integration: {method: ABA864, dt: 0.025, t_max: 3000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/chaos/gali_sonic_vacuum.nc, points_per_decade: 50}
observe:
  lyapunov: {initial: random, half_width: 10}
  gali: {orders: [2, 4, 8], initial: random, half_width: 10}
