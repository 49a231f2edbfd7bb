# A small sweep: 4 amplitudes x 2 disorder strengths, 16 realizations each, N = 4000, t <= 2000.
# granchain run configs/sweep_example.yaml   (rerun any time: finished work is kept)
model: hertz
chain:
  N: 4000
  alpha: 2.0
excitation:
  kind: displacement
  amplitude: 1.0
ensemble:
  realizations: 16
  seed: 1
integration:
  method: SABA2C
  dt: 0.05
  t_max: 2000
output:
  path: results/sweep_example
  points_per_decade: 40
sweep:
  excitation.amplitude: [0.01, 0.1, 1, 10]
  chain.alpha: [1.5, 2.0]
