# Study (c) of docs/MODES.md: does a short chain (N = 200, alpha = 2, F > 0) reach energy
# equipartition in mode space after a displacement of its central bead, and when?  From the
# weakly (u = 0.1, 1) to the strongly nonlinear regime (u = 10, 100), to t = 1e6; xi = e^S / N
# at every sample and the modal energies at the decades.  The energy is meant to reach the
# walls (output.walls: expected).  dt chosen per point by the pilots (dt: auto).
#   granchain run configs/modes/equipartition.yaml -j 2      (about 25 minutes of 2 cores)
model: hertz
chain: {N: 200, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 16, seed: 1}
integration: {method: SABA2C, dt: auto, t_max: 1000000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/modes/equipartition, points_per_decade: 10, walls: expected}
observe:
  modes: {times: [10, 100, 1000, 10000, 100000, 1000000]}
sweep:
  excitation.amplitude: [0.1, 1.0, 3.0, 10.0, 100.0]
