# The chaos study (docs/CHAOS.md), the sonic vacuum: F = 0, displacement u = 1, alpha = 2 (the
# paper's Fig. 4 case); ABA864 dt = 0.025 with one retry, 50 realizations, random deviation
# vector over n0 +- 10, t_max = 3000, N = 8000.
model: hertz
chain: {N: 8000, alpha: 2.0, precompression: false}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 50, seed: 1}
integration: {method: ABA864, dt: 0.025, t_max: 3000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/chaos/chaos_sonic_vacuum.nc, points_per_decade: 50}
observe:
  lyapunov: {initial: random, half_width: 10}
  dvd: {times: [1, 2, 3, 5, 8, 13, 20, 32, 50, 80, 130, 200, 320, 500, 800, 1300, 2000, 3000]}
