# Study (c) of docs/MODES.md, the excited bead: does equipartition come whatever the bead?  A
# displacement of the bead of N//2 +- 50 with the most, or the least, of its linear energy in
# the top 10% of the spectrum (excitation.overlap), u = 1 and 10, N = 200 to t = 1e5, as
# configs/modes/equipartition.yaml otherwise.
#   granchain run configs/modes/equipartition_sites.yaml -j 2      (about 4 minutes of 2 cores)
model: hertz
chain: {N: 200, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0, overlap: {band: 0.1, pick: most, within: 50}}
ensemble: {realizations: 16, seed: 1}
integration: {method: SABA2C, dt: auto, t_max: 100000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/modes/equipartition_sites, points_per_decade: 10, walls: expected}
observe:
  modes: {times: [10, 100, 1000, 10000, 100000]}
sweep:
  excitation.amplitude: [1.0, 10.0]
  excitation.overlap.pick: [most, least]
