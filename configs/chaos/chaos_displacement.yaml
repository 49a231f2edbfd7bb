# The chaos study (docs/CHAOS.md): the finite-time maximum Lyapunov exponent Lambda(t), its
# slope and the deviation vector distribution for the paper's regimes of a displacement
# excitation, alpha = 2, F > 0: near linear (0.01, 0.1), weakly nonlinear (0.6), the crossover
# (1), highly nonlinear (10, 100).  Tangent dynamics needs a method without corrector: ABA864,
# dt per regime (docs/ACCURACY.md) with one retry at dt/2 over 1e-4.  50 realizations, a
# random unit deviation vector over n0 +- 10, t_max = 3000 (a quarter of an hour of 2 cores for
# this file; 1e4 would take 11x longer), N = 8000 so that nothing reaches the walls.
model: hertz
chain: {N: 8000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 50, seed: 1}
integration: {method: ABA864, dt: 0.1, t_max: 3000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/chaos/chaos_displacement, points_per_decade: 50}
observe:
  lyapunov: {initial: random, half_width: 10}
  dvd: {times: [1, 2, 3, 5, 8, 13, 20, 32, 50, 80, 130, 200, 320, 500, 800, 1300, 2000, 3000]}
sweep:
  mode: zip
  excitation.amplitude: [0.01, 0.1, 0.6, 1.0, 10.0, 100.0]
  integration.dt: [0.15, 0.15, 0.1, 0.05, 0.025, 0.02]
