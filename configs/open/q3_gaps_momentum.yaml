# Open question 3 (docs/OPEN.md): where do gaps begin after a momentum excitation?
# The paper: no gaps in the weakly nonlinear regime (0.1 < u <~ 1).  observe.gaps records, per
# realization and contact |n - n0| <= 100, whether (and first when) the contact was open at any
# kick of the integrator, and the snapshots from t = 0.  100 realizations to t = 1000 (most gaps
# open early, while the energy is still concentrated; the full runs of u = 0.6 and 1 to
# t = 1e4 in docs/paper/ tell how many more open later); N = 3000 (the linear front is at
# 0.5 t).  dt per regime (docs/ACCURACY.md), one retry with dt halved over 1e-4.
model: hertz
chain: {N: 3000, alpha: 2.0, precompression: true}
excitation: {kind: momentum, amplitude: 1.0}
ensemble: {realizations: 100, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 1000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/open/q3_gaps_momentum, points_per_decade: 50}
observe:
  gaps: {half_width: 100, interval: 10.0}
sweep:
  mode: zip
  excitation.amplitude: [0.4, 0.6, 0.8, 1.0, 1.5, 2.0, 5.0, 10.0]
  integration.dt: [0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.025, 0.025]
