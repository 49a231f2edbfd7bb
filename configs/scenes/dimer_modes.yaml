# The bands of the dimer of dimer_drive_*.yaml (docs/SCENES.md, "(b)"): granchain modes of the
# same chain, linearized (its gaps: the analysis's gap_low, gap_high).
model: hertz
chain:
  N: 60
  precompression: true
  beads:
    kind: periodic
    pattern: [0, 1]
    kinds:
      - {radius: 1.0}
      - {radius: 1.0, density_kg_m3: 2700.0, youngs_modulus_Pa: 70.0e9, poisson_ratio: 0.33}
ensemble: {realizations: 1, seed: 1}
output: {path: results/scenes/dimer.nc}
