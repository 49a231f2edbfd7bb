# Open question 4 (docs/OPEN.md), a refinement after the map: two displacement amplitudes halfway (on a
# log scale, 6 per decade) between the map's where a boundary lies between two of its points:
# 0.316 (between 0.215 and 0.464: <P>* leaves the linear limit there for both kinds) and 1.47
# (between 1 and 2.15: the displacement's <P>* jumps fivefold there and the kick's beta leaves
# 1.5).  Everything else as the map's: alpha = 2, 100 realizations, N = 2e4, t_max = 1e4,
# SABA2C with one retry at dt/2 over 1e-4, dt as at the neighbouring points (0.05 at 0.316,
# 0.05 at 1.47).  About 10 - 15 min of 2 cores (AMD EPYC).  Resumable, also from cron.
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 100, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 10000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/open/q4_map_displacement_fine, points_per_decade: 50}
sweep:
  mode: zip
  excitation.amplitude: [0.316, 1.47]
  integration.dt: [0.05, 0.05]
