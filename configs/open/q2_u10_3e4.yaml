# Open question 2 (docs/OPEN.md): does beta of the highly nonlinear u = 10 displacement keep
# falling towards the paper's 1.5?  At t = 1e4 we had 1.58 [1.57, 1.58], falling slowly.
# t_max = 3e4, 50 realizations; N = 6e4 so that no energy reaches the walls.  dt: the paper
# point used SABA2C 0.025 with a largest energy error of 6.9e-6 (docs/ACCURACY.md); 0.05 with
# one retry (dt halved for any realization over 1e-4) halves the cost.
model: hertz
chain: {N: 60000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 10.0}
ensemble: {realizations: 50, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 30000, energy_tolerance: 1.0e-4, retries: 1}
output: {path: results/open/q2_u10_3e4.nc, points_per_decade: 50}
