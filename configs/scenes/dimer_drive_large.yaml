# A steel/aluminium dimer driven at its left wall (docs/SCENES.md, "(b)"): the right wall's
# force against the drive's frequency, amplitude a = 1.0 (normalized: delta~), Hertz, F > 0.
# The chain is periodic (no disorder): its 4 realizations are one chain (the analysis's
# bootstrap asks for 4).  N = 60, t <= 1500 (the slowest optical waves cross the chain by
# t_max / 2, where the forces are taken), ramp 100.  Its bands: configs/scenes/dimer_modes.yaml.
# Run by scripts/reproduce_scenes.sh.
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
excitation: {kind: drive, amplitude: 1.0, frequency: 0.5, ramp: 100.0}
ensemble: {realizations: 4, seed: 1}
integration: {method: SABA2, dt: 0.02, t_max: 1500, energy_tolerance: 1.0e-4}
output: {path: results/scenes/dimer_drive_large, points_per_decade: 20}
sweep:
  excitation.frequency: [0.2, 0.3, 0.4, 0.5, 0.55, 0.6, 0.7, 0.8, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.4]
