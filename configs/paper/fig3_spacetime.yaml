# Achilleos, Theocharis & Skokos: Fig. 3, space-time maps of log10 E_n, one realization, u = 0.01, 1, 10.
# Paper scale: N = 2e4, 200 realizations, t <= 1e4, alpha = 2 unless swept; energy error kept
# <= 1e-4 (integration.energy_tolerance flags any realization above it); dt per regime from
# docs/ACCURACY.md.  Run by scripts/reproduce_paper.sh.
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 1, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 2000, energy_tolerance: 1.0e-4}
output: {path: results/paper/fig3_spacetime, points_per_decade: 50}
observe:
  profiles: {times: [2000]}
  spacetime: {half_width: 1000, interval: 5.0, realizations: [0]}
sweep:
  mode: zip
  excitation.amplitude: [0.01, 1.0, 10.0]
  integration.dt: [0.1, 0.05, 0.025]
