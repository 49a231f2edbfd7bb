# The chaos study (docs/CHAOS.md), momentum excitations u-dot = 0.1, 1, 10 (alpha = 2, F > 0):
# as chaos_displacement.yaml (ABA864, 50 realizations, random deviation vector, t_max = 3000,
# N = 8000), dt per regime with one retry at dt/2 over 1e-4.
model: hertz
chain: {N: 8000, alpha: 2.0, precompression: true}
excitation: {kind: momentum, amplitude: 1.0}
ensemble: {realizations: 50, seed: 1}
integration: {method: ABA864, dt: 0.1, t_max: 3000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/chaos/chaos_momentum, points_per_decade: 50}
observe:
  lyapunov: {initial: random, half_width: 10}
  dvd: {times: [1, 2, 3, 5, 8, 13, 20, 32, 50, 80, 130, 200, 320, 500, 800, 1300, 2000, 3000]}
sweep:
  mode: zip
  excitation.amplitude: [0.1, 1.0, 10.0]
  integration.dt: [0.15, 0.05, 0.025]
