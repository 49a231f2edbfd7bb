# The alignment-index study (docs/CHAOS.md, "GALI and SALI: the study") for a momentum
# excitation (one bead kicked), alpha = 2, F > 0: the crossover (1) and highly nonlinear (10).
# As configs/chaos/gali_displacement.yaml otherwise.  Run by scripts/reproduce_chaos.sh.
model: hertz
chain: {N: 8000, alpha: 2.0, precompression: true}
excitation: {kind: momentum, amplitude: 1.0}
ensemble: {realizations: 16, seed: 1}
integration: {method: ABA864, dt: 0.05, t_max: 3000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/chaos/gali_momentum, points_per_decade: 50}
observe:
  lyapunov: {initial: random, half_width: 10}
  gali: {orders: [2, 4, 8], initial: random, half_width: 10}
sweep:
  mode: zip
  excitation.amplitude: [1.0, 10.0]
  integration.dt: [0.05, 0.025]
