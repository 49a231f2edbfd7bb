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


def _pt(kind, amp, beta, half, pstar, se=0.5):
    return open_tables.MapPoint(kind, amp, beta, beta - half, beta + half, pstar, se)


def test_map_boundaries_by_hand():
    D, M = "displacement", "momentum"
    points = [
        # displacement: bands [0.53, 0.57], [0.55, 0.59] (overlaps the first), [0.70, 0.74]
        # (disjoint): beta leaves between 0.1 and 1; <P>*: 8.0, 9.0 (1.0 < 2 * hypot(0.5, 0.5)
        # = 1.41, but > one combined error 0.71), 10.0 (2.0 > 1.41): also between 0.1 and 1
        _pt(D, 0.01, 0.55, 0.02, 8.0), _pt(D, 0.1, 0.57, 0.02, 9.0), _pt(D, 1.0, 0.72, 0.02, 10.0),
        _pt(D, 10.0, 1.50, 0.02, 100.0),
        # momentum: beta flat at 1.5 up to 1, <P>* leaves at once (8.0 -> 12.0)
        _pt(M, 0.01, 1.50, 0.02, 8.0), _pt(M, 0.1, 1.51, 0.02, 12.0), _pt(M, 1.0, 1.50, 0.02, 20.0),
        _pt(M, 10.0, 1.53, 0.02, 110.0),
    ]
    b = open_tables.boundaries(points)
    assert b["displacement: β leaves the linear limit"] == "0.1 – 1"
    assert b["displacement: ⟨P⟩* leaves the linear limit"] == "0.1 – 1"
    assert b["momentum: β leaves the linear limit"] == "not up to 10"  # 1.53 - 0.02 < 1.52
    assert b["momentum: ⟨P⟩* leaves the linear limit"] == "0.01 – 0.1"
    # the kinds' bands overlap only at 10 ([1.48, 1.52] and [1.51, 1.55]): they meet above 1
    assert b["the kinds meet (β bands overlap from)"] == "1 – 10"
    assert b["both kinds measured (with a band) at"] == "0.01 – 10 (4 amplitudes)"


def test_map_boundaries_kinds_meet_needs_every_larger_amplitude():
    D, M = "displacement", "momentum"
    # overlap at 1, not at 10, overlap at 100: they meet only from 100 on (between 10 and 100)
    points = [_pt(D, 1.0, 1.4, 0.05, 20), _pt(M, 1.0, 1.45, 0.05, 30),
              _pt(D, 10.0, 1.5, 0.01, 100), _pt(M, 10.0, 1.6, 0.01, 110),
              _pt(D, 100.0, 1.8, 0.01, 500), _pt(M, 100.0, 1.8, 0.01, 510)]
    assert open_tables.boundaries(points)["the kinds meet (β bands overlap from)"] == "10 – 100"
    # overlapping everywhere: from the smallest common amplitude on
    points[3] = _pt(M, 10.0, 1.5, 0.01, 110)
    assert open_tables.boundaries(points)["the kinds meet (β bands overlap from)"] == "≤ 1"
    # nowhere (the largest differs): not up to the largest
    points[5] = _pt(M, 100.0, 1.9, 0.01, 510)
    assert open_tables.boundaries(points)["the kinds meet (β bands overlap from)"] == \
        "not up to 100"


def test_map_boundaries_a_band_that_falls_a_pstar_that_falls_unequal_errors_and_ties():
    M = "momentum"
    # beta: reference band [1.49, 1.51]; 1.48 +- 0.01 = [1.47, 1.49] touches it (1.49 is not
    # below 1.49: no change); 1.46 +- 0.01 = [1.45, 1.47] lies below it: leaves between 1 and 10
    # <P>*: reference 20 +- 1; 16 +- 1.5 differs by 4.0, 2 * hypot(1.5, 1) = 3.61: it leaves
    # (with the reference's own error twice, 2 * hypot(1.5, 1.5) = 4.24, it would not);
    # 22 +- 0.0 differs by 2.0 = 2 * hypot(0, 1) exactly: a tie is not a change
    points = [_pt(M, 0.01, 1.50, 0.01, 20.0, 1.0), _pt(M, 0.1, 1.48, 0.01, 22.0, 0.0),
              _pt(M, 1.0, 1.48, 0.01, 16.0, 1.5), _pt(M, 10.0, 1.46, 0.01, 16.0, 1.5)]
    b = open_tables.boundaries(points)
    assert b["momentum: β leaves the linear limit"] == "1 – 10"
    assert b["momentum: ⟨P⟩* leaves the linear limit"] == "0.1 – 1"
    assert "the kinds meet (β bands overlap from)" not in b  # one kind only
    assert "both kinds measured (with a band) at" not in b


def test_map_boundaries_touching_bands_overlap_and_points_without_a_band():
    D, M = "displacement", "momentum"
    nan = float("nan")
    # at 10 the bands [1.48, 1.50] and [1.50, 1.52] touch: they overlap; at 1 they do not
    points = [_pt(D, 1.0, 1.40, 0.01, 20), _pt(M, 1.0, 1.50, 0.01, 30),
              _pt(D, 10.0, 1.49, 0.01, 100), _pt(M, 10.0, 1.51, 0.01, 110),
              # no band at 100 for the momentum kick: left out of the meet rule
              _pt(D, 100.0, 1.80, 0.01, 500), open_tables.MapPoint(M, 100.0, 1.6, nan, nan, 9, nan)]
    b = open_tables.boundaries(points)
    assert b["the kinds meet (β bands overlap from)"] == "1 – 10"
    assert b["both kinds measured (with a band) at"] == "1 – 10 (2 amplitudes)"  # not 100
    assert b["momentum: β leaves the linear limit"] == "not up to 10"  # 100 has no band
    # no band at the smallest amplitude: the rule cannot be applied
    points[1] = open_tables.MapPoint(M, 1.0, 1.5, nan, nan, 30, nan)
    b = open_tables.boundaries(points)
    assert b["momentum: β leaves the linear limit"] == "undetermined"
    assert b["momentum: ⟨P⟩* leaves the linear limit"] == "undetermined"
