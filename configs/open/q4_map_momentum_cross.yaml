# Open question 4 (docs/OPEN.md), a refinement after the map: the momentum β curve crosses the
# other kind's near 10 (bands disjoint at 4.64 and 21.5, overlapping at 10), so two amplitudes
# halfway (on a log scale, 6 per decade) between the map's: 6.81 and 14.7, to place the crossing.
# Everything else as the map's high_a (the same dt as at 4.64 - 21.5): alpha = 2, 100
# realizations, N = 2e4, t_max = 1e4, SABA2C dt 0.05 with one retry at dt/2 over 1e-4.
# About 10 - 25 min of 2 cores (AMD EPYC).  Resumable, also from cron (docs/OPEN.md).
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: momentum, amplitude: 1.0}
ensemble: {realizations: 100, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 10000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/open/q4_map_momentum_cross, points_per_decade: 50}
sweep:
  mode: zip
  excitation.amplitude: [6.81, 14.7]
  integration.dt: [0.05, 0.05]
