# The normal modes of the linear chain at the paper's size (N = 2e4), alpha = 3 (docs/MODES.md,
# study (a): the density of states, P_k and the localization length against omega):
#   granchain modes configs/modes/spectrum_alpha3.yaml          (about 5 min on 2 cores)
#   granchain plot results/modes/spectrum_alpha3_modes_analysis.nc -k spectrum -o spectrum.png
# Writes results/modes/spectrum_alpha3_modes.nc (frequencies, participation numbers, centres,
# localization lengths; no shapes) and its analysis.  --set chain.N=2000 for a few seconds.
model: hertz
chain: {N: 20000, alpha: 3.0}
ensemble: {realizations: 16, seed: 1}
output: {path: results/modes/spectrum_alpha3.nc}
