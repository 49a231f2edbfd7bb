# Open question 1 (docs/OPEN.md): does beta of the weakly nonlinear u = 0.2 displacement pass 1?
# The paper (Achilleos, Theocharis & Skokos, arXiv:1509.03551) saw beta saturate below 1 for
# 10^2 < t < 10^3 "but eventually" exceed 1; at t = 1e4 we had 0.96 [0.92, 0.99].
# t_max = 3e4 with N = 4e4 so that no energy reaches the walls (the linear front moves at
# about 0.5 sites per unit time); method and dt as for Fig. 5 (docs/ACCURACY.md).
model: hertz
chain: {N: 40000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 0.2}
ensemble: {realizations: 200, seed: 1}
integration: {method: ABA864, dt: 0.15, t_max: 30000, energy_tolerance: 1.0e-4}
output: {path: results/open/q1_u02_long.nc, points_per_decade: 50}
