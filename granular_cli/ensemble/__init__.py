"""Running an ensemble: one realization and its retries (realization.py), the executor that
computes realizations for run, --join and modes (executor.py), where they run (backends.py)
and what advances them (engines/), the checkpoint's parts and states (checkpoint.py), claims
and shared outputs (claims.py, join.py), whole-or-absent files (files.py), merges and grown
runs (merge.py), the run file (store.py), the outcome (outcome.py), the observation steps
(schedule.py), sweeps (sweep.py), the modes file (modes_pipeline.py), the run itself
(pipeline.py) and every identity and hash rule (identity.py)."""
