# Dissipation against spreading (docs/SCENES.md, "(c)"): the paper's Hertz chain (alpha = 2,
# F > 0) after one bead's displacement u = 1 (weakly nonlinear), with dashpots g (the relative
# velocity of touching beads) over six decades.  N = 2000, 16 realizations, t <= 2000.  The
# dashpots couple every bead: a damped run integrates the whole chain.  Run by
# scripts/reproduce_scenes.sh.
model: hertz
chain: {N: 2000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 16, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 2000, energy_tolerance: 1.0e-4}
output: {path: results/scenes/dashpot, points_per_decade: 50}
dissipation: {kind: dashpot, gamma: 0.001}
sweep:
  dissipation.gamma: [0.0001, 0.001, 0.01, 0.1, 1.0, 10.0]
