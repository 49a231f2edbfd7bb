# The trade between models (docs/MODELS.md): the hertz chain after a displacement excitation of the
# central bead, on the amplitude map's grid u = 0.01 ... 10 (3 per decade), alpha = 2, N = 2e4,
# t_max = 1e4, 100 realizations, seed 1: the same chains, the same dt per amplitude and the
# same sample times for all four models (hertz, fput4, fput3, harmonic), so that each pairs
# with hertz point by point (analysis.compare_paired).  dt per amplitude as the amplitude map
# (configs/open/q4_map_displacement_*.yaml), one retry at dt/2 over 1e-4.
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 100, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 10000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/models/displacement_hertz, points_per_decade: 50}
sweep:
  mode: zip
  excitation.amplitude: [0.01, 0.0215, 0.0464, 0.1, 0.215, 0.464, 1.0, 2.15, 4.64, 10.0]
  integration.dt: [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.1, 0.05, 0.05, 0.05]
