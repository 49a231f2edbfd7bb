# Achilleos, Theocharis & Skokos: Figs. 9, 10, 11: Hertz chain, momentum u-dot = 0.01 ... 100.
# Paper scale: N = 2e4, 200 realizations, t <= 1e4, alpha = 2 unless swept; energy error kept
# <= 1e-4 (integration.energy_tolerance flags any realization above it); dt per regime from
# docs/ACCURACY.md.  Run by scripts/reproduce_paper.sh.
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: momentum, amplitude: 1.0}
ensemble: {realizations: 200, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 10000, energy_tolerance: 1.0e-4}
output: {path: results/paper/fig9_momentum, points_per_decade: 50}
observe:
  profiles: {times: [1500, 5000, 10000]}
sweep:
  mode: zip
  excitation.amplitude: [0.01, 0.1, 0.2, 0.4, 1.0, 10.0, 100.0]
  integration.dt: [0.1, 0.1, 0.05, 0.05, 0.05, 0.025, 0.02]
