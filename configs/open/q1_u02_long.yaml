# Open question 1 (docs/OPEN.md): does beta of the weakly nonlinear u = 0.2 displacement pass 1?
# The paper (Achilleos, Theocharis & Skokos, arXiv:1509.03551) saw beta saturate below 1 for
# 10^2 < t < 10^3 "but eventually" exceed 1; at t = 1e4 we had 0.96 [0.92, 0.99].
# t_max = 3e4 with N = 4e4 so that no energy reaches the walls (the linear front moves at
# about 0.5 sites per unit time).  Method and dt: SABA2C dt = 0.2 with one retry at dt/2 over
# 1e-4 (the retry: docs/ACCURACY.md, "Retries"; the step: a pilot, docs/OPEN.md section 1).
# The pilot, realizations 0 and 1 to t = 3e4 (2026-12-13, Intel Xeon), gave largest energy errors
# 7.7e-6 and 2.3e-6 (bounded, not growing) and log10 m2(3e4) within 1e-5 of ABA864 dt = 0.15
# (the Fig. 5 method) at 0.59x its time; the 200 then needed no retry (largest 3.1e-5).
model: hertz
chain: {N: 40000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 0.2}
ensemble: {realizations: 200, seed: 1}
integration: {method: SABA2C, dt: 0.2, t_max: 30000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/open/q1_u02_long.nc, points_per_decade: 50}
