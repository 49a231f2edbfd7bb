# Open question 4 (docs/OPEN.md): the map of spreading against the amplitude that the paper
# describes but never draws: beta(t = 1e4) with its band and <P>* against the momentum
# amplitude, 13 values log-spaced (3 per decade) from 0.01 to 100 in six sweeps (low, mid_a,
# mid_b, high_a, high_b, high_c: each about an hour of 2 cores (momentum high_b about 80 min), estimated from the runs so far); this one: 21.5, 46.4 (of highly nonlinear, 4.64 - 100)
# alpha = 2, 100 realizations, N = 2e4, t_max = 1e4 as the paper; dt larger than the paper's
# (it kept 5-100x below 1e-4 at paper scale, docs/ACCURACY.md), one retry at dt/2 over 1e-4 as the net.  Resumable, also from cron (docs/OPEN.md).
model: hertz
chain: {N: 20000, alpha: 2.0, precompression: true}
excitation: {kind: momentum, amplitude: 1.0}
ensemble: {realizations: 100, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 10000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/open/q4_map_momentum_high_b, points_per_decade: 50}
sweep:
  mode: zip
  excitation.amplitude: [21.5, 46.4]
  integration.dt: [0.05, 0.025]
