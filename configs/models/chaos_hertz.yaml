# Λ between models (docs/MODELS.md, "Chaos"): the hertz chain with tangent dynamics on the chaos
# study's chains and grid (configs/chaos/chaos_displacement.yaml: alpha = 2, N = 8000, t_max =
# 3000, ABA864 with its dt per amplitude, a random unit deviation over n0 +- 10), at the
# amplitudes where the FPUT chains run (u <= 1), 24 realizations; the four models on the same
# chains, paired with Hertz by scripts/models_chaos.py.
model: hertz
chain: {N: 8000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 24, seed: 1}
integration: {method: ABA864, dt: 0.1, t_max: 3000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/models_chaos/chaos_hertz, points_per_decade: 50}
observe:
  lyapunov: {initial: random, half_width: 10}
sweep:
  mode: zip
  excitation.amplitude: [0.01, 0.1, 0.6, 1.0]
  integration.dt: [0.15, 0.15, 0.1, 0.05]
