# A quick look: 8 realizations of a 2000-bead disordered Hertz chain (alpha = 2) after a
# displacement u = 1 of the central bead, to t = 1000.  21 s on the 2-core AMD EPYC development
# machine (2026-12-18), compiling the kernels included.
model: hertz
chain:
  N: 2000
  alpha: 2.0
  precompression: true
excitation:
  kind: displacement
  amplitude: 1.0
ensemble:
  realizations: 8
  seed: 1
integration:
  method: SABA2C
  dt: 0.1
  t_max: 1000
output:
  path: results/quickstart.nc
  points_per_decade: 20
observe:
  profiles:
    times: [100, 300, 1000]  # each profile wide enough for its eta fit (no narrow warning)
