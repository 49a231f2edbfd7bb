# Study (d) of docs/MODES.md: a displacement of the central bead with the total energy E
# fixed (excitation.energy: each realization's amplitude solved from it; E = 0.25 and 25 are
# about u = 1 and u = 10), N = 200, alpha = 2, to t = 1e5; against one normal mode of the same
# energy: configs/modes/equal_energy_mode.yaml.
#   granchain run configs/modes/equal_energy_site.yaml -j 2      (about 2 minutes of 2 cores)
model: hertz
chain: {N: 200, alpha: 2.0, precompression: true}
excitation: {kind: displacement, energy: 0.25}
ensemble: {realizations: 16, seed: 1}
integration: {method: SABA2C, dt: auto, t_max: 100000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/modes/equal_energy_site, points_per_decade: 10, walls: expected}
observe:
  modes: {times: [10, 100, 1000, 10000, 100000]}
sweep:
  excitation.energy: [0.25, 25.0]
