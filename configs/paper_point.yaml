# One paper-scale ensemble point (Achilleos, Theocharis & Skokos, Figs. 4 and 6): the Hertz chain
# with precompression, alpha = 2, displacement u = 1 of the central bead, N = 2e4 beads,
# 200 disorder realizations, t up to 1e4, every realization's energy error <= 1e-4.
# The cheapest way there (docs/ACCURACY.md): the paper's SABA2C at dt = 0.1, rerunning the few
# realizations that pass 1e-4 (4 of 200) at dt = 0.05 (retries: 1).  About 5 minutes on
# 2 cores; without retries ABA864 dt = 0.15 (6.5 minutes) or SABA2C dt = 0.05.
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
  energy_tolerance: 1.0e-4
  retries: 1
output:
  path: results/paper_point.nc
  points_per_decade: 50
observe:
  profiles:
    times: [1500, 5000, 10000]
