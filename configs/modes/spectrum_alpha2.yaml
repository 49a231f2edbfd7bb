# The normal modes of the paper's disorder (alpha = 2) on a short chain:
#   granchain modes configs/modes/spectrum_alpha2.yaml     (a few seconds on 2 cores)
#   granchain plot results/modes/spectrum_alpha2_modes_analysis.nc -k spectrum -o spectrum.png
# Writes results/modes/spectrum_alpha2_modes.nc (frequencies, participation numbers, centres,
# localization lengths) and its analysis (docs/MODES.md).
model: hertz
chain: {N: 2000, alpha: 2.0}
ensemble: {realizations: 8, seed: 1}
output: {path: results/modes/spectrum_alpha2.nc}
