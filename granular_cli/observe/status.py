"""What the realization driver itself records per realization (not observed: the run's own
record): blow-ups, the largest energy error, the time step used, the tolerance flag; and the
detection constants they are defined by."""

from __future__ import annotations

import numpy as np

from .base import IN_TIME, NORMALIZED_TIME, Variable, num

#: a realization whose relative energy error passes this (or turns non-finite) has blown up:
#: it stops at once; its later samples are NaN and blow_up_time says when
BLOWUP_ENERGY_ERROR = 0.1
BLOWUP_CHECK_STEPS = 1000  # the energy is checked at least this often (steps), besides samples
#: the energy error a blown-up realization's suggested dt aims at (the project's usual target)
SUGGEST_DT_TOLERANCE = 1e-4

STATUS_VARIABLES = (
    Variable("blow_up_time", ("realization",), NORMALIZED_TIME,
             f"time the realization blew up (energy error > {num(BLOWUP_ENERGY_ERROR)} or "
             f"non-finite; its later samples are NaN), NaN if it did not" + IN_TIME),
    Variable("energy_error_max", ("realization",), "1", "largest energy_error of the realization"),
    Variable("dt_used", ("realization",), NORMALIZED_TIME,
             "time step of the realization: integration.dt, or dt / 2^k after k retries"
             + IN_TIME),
    Variable("energy_tolerance_exceeded", ("realization",), "1",
             "1 where energy_error_max > integration.energy_tolerance", np.uint8),
)

#: what a realization's result holds besides its observables (read back by the store)
RECORD = ("blow_up_time", "blow_up_error", "dt_to_try", "dt_used")
