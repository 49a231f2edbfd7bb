# The amplitude map's momentum point at 4.64 (configs/open/q4_map_momentum_high_a.yaml) as a single run: the
# same spec and seeds, so the same 100 chains and initial states (the trajectories are
# bit-identical only on the same machine: docs/OPEN.md, question 4); kept as a run file so that
# scripts/paired_kinds.py can pair it with the other kind's.
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: momentum, amplitude: 4.64}
ensemble: {realizations: 100, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 10000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/open/q4_pairs/u4.64_momentum.nc, points_per_decade: 50}
