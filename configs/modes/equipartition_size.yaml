# Study (c) of docs/MODES.md, the chain's length: u = 10 (strongly nonlinear) in chains of
# N = 100, 200 and 500 beads to t = 1e5, as configs/modes/equipartition.yaml otherwise.
#   granchain run configs/modes/equipartition_size.yaml -j 2      (about 5 minutes of 2 cores)
model: hertz
chain: {N: 200, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 10.0}
ensemble: {realizations: 16, seed: 1}
integration: {method: SABA2C, dt: auto, t_max: 100000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/modes/equipartition_size, points_per_decade: 10, walls: expected}
observe:
  modes: {times: [10, 100, 1000, 10000, 100000]}
sweep:
  chain.N: [100, 200, 500]
