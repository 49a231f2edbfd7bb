# The reference of dashpot.yaml: the same chain, excitation and scale without dissipation.
model: hertz
chain: {N: 2000, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 16, seed: 1}
integration: {method: SABA2C, dt: 0.05, t_max: 2000, energy_tolerance: 1.0e-4}
output: {path: results/scenes/dashpot_none.nc, points_per_decade: 50}
