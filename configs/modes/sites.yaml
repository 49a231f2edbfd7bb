# Study (b) of docs/MODES.md: a displacement of one bead chosen by its overlap with the
# localized high-frequency modes (excitation.overlap: the bead of N//2 +- 100 whose excitation
# puts the most, or the least, of its linear energy into the top 10% of the spectrum, turned
# to n0 = N//2), the paper's chains (alpha = 2, F > 0, N = 2e4) to t = 1e4, with tangent
# dynamics (ABA864, dt 0.15 as the chaos study's near-linear points, one retry at dt/2 over
# 1e-4).  The beads as drawn (n0 = N//2 itself): configs/modes/sites_centre.yaml.
#   granchain run configs/modes/sites.yaml -j 2      (about 25 minutes of 2 cores)
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 0.1, overlap: {band: 0.1, pick: most, within: 100}}
ensemble: {realizations: 16, seed: 1}
integration: {method: ABA864, dt: 0.15, t_max: 10000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/modes/sites, points_per_decade: 20}
observe:
  lyapunov: {initial: random, half_width: 10}
sweep:
  excitation.amplitude: [0.1, 1.0]
  excitation.overlap.pick: [most, least]
