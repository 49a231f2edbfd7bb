# One normal mode of a finite Hertz chain (alpha = 2, F > 0): does its energy stay in the mode
# or spread over mode space?  The excitation covers the whole chain, so energy is at the walls
# from t = 0 (output.walls: expected).  docs/MODES.md.
#   granchain run configs/modes/single_mode.yaml && granchain analyze results/modes/single_mode.nc
#   granchain plot results/modes/single_mode_analysis.nc -k equipartition -o xi.png
model: hertz
chain: {N: 256, alpha: 2.0}
excitation: {kind: mode, frequency: 0.5, amplitude: 3.0}
ensemble: {realizations: 8, seed: 1}
integration: {method: ABA864, dt: 0.1, t_max: 10000}
output: {path: results/modes/single_mode.nc, points_per_decade: 20, walls: expected}
observe:
  modes: {times: [1, 100, 10000]}
