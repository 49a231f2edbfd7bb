# Achilleos, Theocharis & Skokos: Figs. 5, 6: weakly nonlinear displacement u = 0.2, 0.4, 0.6.
# Paper scale: N = 2e4, 200 realizations, t <= 1e4, alpha = 2 unless swept; energy error kept
# <= 1e-4 (integration.energy_tolerance flags any realization above it); dt per regime from
# docs/ACCURACY.md.  Run by scripts/reproduce_paper.sh.
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 0.2}
ensemble: {realizations: 200, seed: 1}
integration: {method: ABA864, dt: 0.15, t_max: 10000, energy_tolerance: 1.0e-4}
output: {path: results/paper/fig5_weakly_nonlinear, points_per_decade: 50}
observe:
  gaps: {half_width: 100, interval: 10.0}
sweep:
  excitation.amplitude: [0.2, 0.4, 0.6]
