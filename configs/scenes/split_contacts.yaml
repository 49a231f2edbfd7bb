# The paper's disorder split in two (docs/SCENES.md, "(a)"): chain.beads.kind contacts
# (radii: the paper's masses and contacts; masses: its masses, every contact a mean one;
# contacts: its contacts, every mass the mean bead's), at the paper's excitations and three of
# its amplitudes.  N = 8000, 48 realizations, t <= 4000, alpha = 2; dt per regime as the
# paper's configs.  Run by scripts/reproduce_scenes.sh.
model: hertz
chain: {N: 8000, alpha: 2.0, precompression: true, beads: {kind: contacts}}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 48, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 4000, energy_tolerance: 1.0e-4}
output: {path: results/scenes/split_contacts, points_per_decade: 50}
sweep:
  mode: zip
  excitation.kind: [displacement, displacement, displacement, momentum, momentum, momentum]
  excitation.amplitude: [0.01, 1.0, 10.0, 0.01, 1.0, 10.0]
  integration.dt: [0.1, 0.05, 0.025, 0.1, 0.05, 0.025]
