# Study (b) of docs/MODES.md, the reference: the same chains, excitation and integration as
# configs/modes/sites.yaml, but the bead n0 = N//2 of each drawn chain, whatever its modes.
#   granchain run configs/modes/sites_centre.yaml -j 2      (about 10 minutes of 2 cores)
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 0.1}
ensemble: {realizations: 16, seed: 1}
integration: {method: ABA864, dt: 0.15, t_max: 10000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/modes/sites_centre, points_per_decade: 20}
observe:
  lyapunov: {initial: random, half_width: 10}
sweep:
  excitation.amplitude: [0.1, 1.0]
