# The alignment-index study (docs/CHAOS.md, "GALI and SALI: the study"): GALI_2, GALI_4 and
# GALI_8 (k = 8 deviation vectors) beside Lambda(t) of the same orbits (observe.lyapunov's own
# vector), for the paper's regimes of a displacement excitation, alpha = 2, F > 0: near linear
# (0.1), the crossover (1), highly nonlinear (10, 100).  ABA864, dt per regime as the Lambda
# study (configs/chaos/chaos_displacement.yaml); 16 realizations, t_max = 3000, N = 8000 so that
# nothing reaches the walls.  Run by scripts/reproduce_chaos.sh.
model: hertz
chain: {N: 8000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 16, seed: 1}
integration: {method: ABA864, dt: 0.05, t_max: 3000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/chaos/gali_displacement, points_per_decade: 50}
observe:
  lyapunov: {initial: random, half_width: 10}
  gali: {orders: [2, 4, 8], initial: random, half_width: 10}
sweep:
  mode: zip
  excitation.amplitude: [0.1, 1.0, 10.0, 100.0]
  integration.dt: [0.15, 0.05, 0.025, 0.02]
