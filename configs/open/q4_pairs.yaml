# The amplitude map's points at 4.64, 10 and 21.5, both kinds (configs/open/q4_map_*_high_a.yaml
# and _high_b.yaml) as a sweep of their own: the same spec and seeds, so the same 100 chains and
# initial states (the trajectories are bit-identical only on the same machine: docs/OPEN.md,
# question 4); kept as run files so that scripts/paired_kinds.py can pair the two kinds of an
# amplitude (docs/open/paired_kinds.md).  About 50 min of 2 cores (AMD EPYC).
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 100, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 10000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/open/q4_pairs, points_per_decade: 50}
sweep:
  mode: product
  excitation.amplitude: [4.64, 10.0, 21.5]
  excitation.kind: [displacement, momentum]
