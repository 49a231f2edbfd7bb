# One paper-scale ensemble point (Achilleos, Theocharis & Skokos, Figs. 4 and 6): the Hertz chain
# with precompression, alpha = 2, displacement u = 1 of the central bead, N = 2e4 beads,
# 200 disorder realizations, t up to 1e4, SABA2C with dt = 0.1 (energy error ~1e-5).
model: hertz
chain:
  N: 20000
  alpha: 2.0
  precompression: true
excitation:
  kind: displacement
  amplitude: 1.0
ensemble:
  realizations: 200
  seed: 1
integration:
  method: SABA2C
  dt: 0.1
  t_max: 10000
output:
  path: results/paper_point.nc
  points_per_decade: 50
observe:
  profiles:
    times: [1500, 5000, 10000]
