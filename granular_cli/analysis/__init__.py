"""Analysis of ensemble runs (docs/MODEL.md §6, docs/ANALYSIS.md): beta, <P>, <P>*, energy
profiles and their slopes, gap probabilities, velocity fronts, the Lyapunov exponent and the
DVD.  Pure functions over arrays and xarray Datasets; no files.

numerics   FD8 and the end stencils, the log10 t grid, LOWESS, beta and its bootstrap band,
           the OLS power-law fit, time averages, the mean over realizations
spreading  beta, <P>, <P>*, the centre energy, the energy error: their reducers
profiles   the energy profiles and eta (with the narrow-range flag); the space-time maps
fronts     the leading pulse of the velocity snapshots, gamma
gaps       the gap probabilities
chaos      Lambda, its slope, the chaos criterion and onset; the DVD
modes      mode space: <xi> and the equipartition time, the modal energy shares; the
           analysis of a modes file (density of states, <P_k>, <l_k> against frequency)
scene      a driven wall's transmission (the walls' RMS forces), the energy dashpots leave
paired     beta_a - beta_b of two runs of the same chains (compare_paired)
summary    the summary table and the run label
context    the parameters and the reducers' context (Reduction)
reduce     the run checks, the usable realizations and ``analyze``
"""

from ..interface.errors import AnalysisError  # noqa: F401 (defined without xarray: errors.py)
from .numerics import (FD8, REDUCE_BLOCK_BYTES, band_variables, beta_curve,  # noqa: F401
                       bootstrap_band, bootstrap_beta, centred_index, derivative_fd8,
                       fit_power_law, half_window_points, log_grid, mean_over_realizations,
                       smooth_lowess, time_average, value_at, var_attrs)
from .context import AnalysisParams, Reduction  # noqa: F401
from .spreading import (beta_end_attrs, participation_star, reduce_beta,  # noqa: F401
                        reduce_center_energy, reduce_energy_error, reduce_participation)
from .profiles import (ETA_NARROW_FACTOR, narrow_fit, profile_fits, profile_slope,  # noqa: F401
                       reduce_profiles, reduce_spacetime, symmetrized_profile)
from .fronts import (FRONT_PULSE_FRACTION, FRONT_THRESHOLD, FRONT_WIDTH, fronts,  # noqa: F401
                     is_pulse_front, leading_pulse, pulse_width, reduce_velocities,
                     velocity_front)
from .gaps import GAP_NEAR, reduce_gaps  # noqa: F401
from .scene import reduce_dissipated, reduce_transmission  # noqa: F401
from .gali import (GALI_THRESHOLD, LOG10_GALI_FLOOR, first_below, median_time,  # noqa: F401
                   reduce_gali)
from .chaos import (CHAOS_MIN_SAMPLES, CHAOS_SLOPE, DVD_MAP_MARGIN, chaos_onset,  # noqa: F401
                    decade_judged, decade_slopes, reduce_dvd, reduce_lyapunov)
from .modes import (EQUIPARTITION_TOLERANCE, XI_EQUIPARTITION, analyze_modes,  # noqa: F401
                    reduce_mode_energy, reduce_mode_fraction)
from .summary import format_summary, narrow_eta_warnings, run_label, summary_row  # noqa: F401
from .reduce import REQUIRED_RUN_VARIABLES, analyze, check_run  # noqa: F401
from .paired import compare_paired, paired_beta_difference  # noqa: F401
