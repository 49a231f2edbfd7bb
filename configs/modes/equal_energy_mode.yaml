# Study (d) of docs/MODES.md: one normal mode with the total energy of
# configs/modes/equal_energy_site.yaml (E = 0.25 and 25): the mode nearest omega = 0.3 (low
# frequency, extended over the chain) and nearest omega = 1.2 (high, localized on a few
# beads; every realization's spectrum reaches above 1.37), N = 200, alpha = 2, to t = 1e5.
#   granchain run configs/modes/equal_energy_mode.yaml -j 2      (about 4 minutes of 2 cores)
model: hertz
chain: {N: 200, alpha: 2.0, precompression: true}
excitation: {kind: mode, frequency: 0.3, energy: 0.25}
ensemble: {realizations: 16, seed: 1}
integration: {method: SABA2C, dt: auto, t_max: 100000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/modes/equal_energy_mode, points_per_decade: 10, walls: expected}
observe:
  modes: {times: [10, 100, 1000, 10000, 100000]}
sweep:
  excitation.frequency: [0.3, 1.2]
  excitation.energy: [0.25, 25.0]
