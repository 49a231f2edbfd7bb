# Open question 2 (docs/OPEN.md), the long run: u = 10 displacement to t_max = 1e5.
# 16 realizations (question 2 asks >= 10, as many as the time allows: 97 minutes of both cores
# on the 2-core AMD EPYC development machine, 2026-12-17, 10.5 - 13 core-minutes a realization);
# N = 1.5e5 so that nothing reaches the walls; SABA2C 0.05 with one retry as for q2_u10_3e4.yaml.
model: hertz
chain: {N: 150000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 10.0}
ensemble: {realizations: 16, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 100000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/open/q2_u10_1e5.nc, points_per_decade: 50}
