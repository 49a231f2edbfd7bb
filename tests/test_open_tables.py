"""scripts/open_tables.py: where beta crosses 1 (open question 1), by hand."""

import importlib.util
from pathlib import Path

import numpy as np

_spec = importlib.util.spec_from_file_location(
    "open_tables", Path(__file__).parent.parent / "scripts" / "open_tables.py")
open_tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(open_tables)


def test_crossing_interpolates_in_log_t():
    # 0.95 at 10^3, 1.05 at 10^4: 1 is halfway, at 10^3.5 = 3162
    t = np.array([10.0, 100.0, 1000.0, 10000.0])
    assert open_tables.crossing(t, np.array([1.2, 0.9, 0.95, 1.05])) == "3.16e+03"


def test_crossing_last_one_from_below_and_the_other_cases():
    t = np.array([100.0, 1000.0, 10000.0, 100000.0])
    # above, below, above, above: the last crossing from below is between 10^3 and 10^4
    # 0.8 at 10^3, 1.2 at 10^4: 1 at 10^(3 + 0.2/0.4) = 3162
    assert open_tables.crossing(t, np.array([1.1, 0.8, 1.2, 1.3])) == "3.16e+03"
    assert open_tables.crossing(t, np.array([0.9, 0.92, 0.95, 0.99])) == "> 1e+05"  # not yet
    assert open_tables.crossing(t, np.array([1.1, 1.2, 1.3, 1.4])) == "–"  # never below
    assert open_tables.crossing(np.array([10.0, 50.0]), np.array([0.5, 0.6])) == "–"  # t < 1e2
