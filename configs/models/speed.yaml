# The cost of each model at the paper's scale (docs/MODELS.md): the same chains (seed 1, N = 2e4,
# alpha = 2) after a displacement u = 0.1 (where fput3 and fput4 agree with Hertz), to
# t_max = 1e4, 16 realizations, SABA2C dt = 0.1 for all four models; the wall time of each point
# (granchain run's line "model=...: 16 realizations in S s") gives the speed-ups.
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 0.1}
ensemble: {realizations: 16, seed: 1}
integration: {method: SABA2C, dt: 0.1, t_max: 10000}
output: {path: results/models/speed, points_per_decade: 50}
sweep:
  model: [hertz, fput4, fput3, harmonic]
