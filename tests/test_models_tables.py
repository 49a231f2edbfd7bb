"""scripts/models_tables.py: the models' tables from hand-written point files (no run file),
and the plan and wall times of scripts/models_point.py."""

import importlib.util
import json
import time
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parent.parent / "scripts"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


tables = _load("models_tables")
points = _load("models_point")


def _model(paired=None, blown=0, wall=None, computed=100, R=100, beta=0.7):
    band = None if beta is None else [beta - 0.1, beta + 0.1]
    return {"realizations": R, "blown_up": blown, "beta": beta, "beta_ci": band,
            "pstar": 10.0, "pstar_se": 1.0, "analysis": None, "wall_s": wall,
            "computed": computed, "paired": paired}


def _paired(d_ci, pa, p_ci, pb=10.0, d=None):
    return {"realizations": 100, "t_last": 1e4, "diff_last": sum(d_ci) / 2 if d is None else d,
            "diff_last_ci": list(d_ci), "t_centered": 3e3, "diff_centered": 0.0,
            "diff_centered_ci": [0.0, 0.0], "pstar_a": pa, "pstar_b": pb,
            "pstar_diff": pa - pb, "pstar_diff_ci": list(p_ci)}


def _point(u, models):
    hertz = _model(wall=100.0)
    del hertz["paired"]
    return {"kind": "displacement", "amplitude": u, "point": f"amplitude={u:g}_dt=0.1",
            "spec": {"N": 20000, "alpha": 2.0, "seed": 1, "realizations": 100,
                     "t_max": 10000.0, "dt": 0.1, "method": "SABA2C"},
            "bootstrap": 200, "models": {"hertz": hertz, **models},
            "machine": {"cpu": "AMD EPYC", "cores": 2}, "date": "2026-12-20T10:00:00+00:00",
            "granchain": "0.5.0", "command": "scripts/reproduce_models.sh -j 2"}


# u = 0.1, Hertz's <P>* = 10:
#  fput4: Δβ band [-0.01, +0.01] (at the tolerance: inside), Δ<P>* band [-0.05, +0.05] -> [-0.5%,
#         +0.5%]: agrees at both; no wall time: no speed-up
#  fput3: Δβ band [-0.004, +0.009], Δ<P>* band [-0.15, +0.19] / 10 -> [-1.5%, +1.9%]: agrees at
#         both; 50 s for 100 realizations against Hertz's 100 s: 2.00x
#  harmonic: Δβ band [-0.03, -0.011]: outside 0.01, inside 0.05; Δ<P>* band [-0.98, -0.1] / 10
#         (Hertz's <P>*, not the model's 9.5: -0.98 / 9.5 = -10.3%) -> [-9.8%, -1%]: outside
#         2%, inside 10%; 10 s for the 40 of 100 realizations computed (60 from the checkpoint):
#         0.25 s each against 1 s: 4.00x
# => cheapest within 0.01 / 2%: fput3; within 0.05 / 10%: harmonic
P1 = _point(0.1, {
    "fput4": _model(_paired((-0.01, 0.01), 10.0, (-0.05, 0.05))),
    "fput3": _model(_paired((-0.004, 0.009), 10.02, (-0.15, 0.19)), wall=50.0),
    "harmonic": _model(_paired((-0.03, -0.011), 9.5, (-0.98, -0.1), d=-0.02), wall=10.0, computed=40)})
# u = 1: fput4's bands are inside both, but 2 of its realizations blew up: it does not agree;
# every fput3 realization blew up (nothing paired); harmonic far off => hertz at both
P2 = _point(1.0, {
    "fput4": _model(_paired((-0.001, 0.001), 10.0, (-0.01, 0.01)), blown=2),
    "fput3": {**_model(None, blown=100, beta=None), "pstar": None, "pstar_se": None},
    "harmonic": _model(_paired((-0.5, -0.3), 7.0, (-3.5, -2.5)))})


def _write(tmp_path, *pts):
    for p in pts:
        (tmp_path / f"{p['kind']}_u={p['amplitude']:g}.json").write_text(json.dumps(p))
    return tmp_path


def test_agreement_by_hand():
    m = P1["models"]
    assert [tables.agrees(m[k], (0.01, 0.02)) for k in ("fput4", "fput3", "harmonic")] == \
        [True, True, False]
    assert [tables.agrees(m[k], (0.05, 0.10)) for k in ("fput4", "fput3", "harmonic")] == \
        [True, True, True]
    rel, band = tables.pstar_rel(m["harmonic"]["paired"])
    assert rel == pytest.approx(-0.05) and band == pytest.approx([-0.098, -0.01])
    assert not tables.agrees(P2["models"]["fput4"], (0.05, 0.10))  # blown up
    assert not tables.agrees(P2["models"]["fput3"], (0.05, 0.10))  # nothing paired
    assert tables.speedup(P1, "fput3") == pytest.approx(2.0)
    assert tables.speedup(P1, "harmonic") == pytest.approx(4.0)
    assert tables.speedup(P1, "fput4") is None


def test_the_decision_table_from_point_files_alone(tmp_path):
    md = tables.render(tables.load_points(_write(tmp_path, P2, P1)), "POINTS")
    lines = md.splitlines()
    tight = lines.index("## The cheapest model that agrees with Hertz: |Δβ| ≤ 0.01, "
                        "|Δ⟨P⟩*|/⟨P⟩* ≤ 2%")
    loose = lines.index("## The cheapest model that agrees with Hertz: |Δβ| ≤ 0.05, "
                        "|Δ⟨P⟩*|/⟨P⟩* ≤ 10%")
    assert lines[tight + 2:tight + 5] == ["| kind | u = 0.1 | u = 1 |", "|---|---|---|",
                                          "| displacement | fput3 | hertz |"]
    assert lines[loose + 2:loose + 5] == ["| kind | u = 0.1 | u = 1 |", "|---|---|---|",
                                          "| displacement | harmonic | hertz |"]
    # the advice (granular_cli/estimates/advice.py) says fput3 at 0.05 / 10% for u = 0.1
    assert lines[tight + 6] == ("Where granular_cli/estimates/advice.py (what `granchain status` says) "
                                "differs: nowhere.")
    assert lines[loose + 6] == ("Where granular_cli/estimates/advice.py (what `granchain status` says) "
                                "differs: displacement u = 0.1: harmonic (advice: fput3).")
    assert ("Departs from Hertz (displacement, 0.01 / 2%): fput4 from u = 1; fput3 from u = 1; "
            "harmonic from u = 0.1  ") in lines
    assert ("Departs from Hertz (displacement, 0.05 / 10%): fput4 from u = 1; fput3 from u = 1; "
            "harmonic from u = 1  ") in lines


def test_the_point_rows(tmp_path):
    rows = tables.point_rows(P1)
    assert rows[0] == "| 0.1 | hertz | 0.700 [0.600, 0.800] | – | 10.00 | – | – | 100 | 0 | 100.0 | 1 | – | – |"
    assert rows[3] == ("| 0.1 | harmonic | 0.700 [0.600, 0.800] | -0.020 [-0.030, -0.011] | 9.50 "
                       "| -0.050 [-0.098, -0.010] | – | 100 | 0 | 10.0 | 4.00× (resumed) | ✗ | ✓ |")
    assert tables.point_rows(P2)[2] == "| 1 | fput3 | – | – | – | – | – | 0 | 100 | – | – | ✗ | ✗ |"
    # every realization ran away in 2 s: that time is no cost, there is no speed-up to give
    ran = {**P2, "models": {**P2["models"], "fput3": {**P2["models"]["fput3"], "wall_s": 2.0}}}
    assert tables.point_rows(ran)[2] == "| 1 | fput3 | – | – | – | – | – | 0 | 100 | 2.0 | – | ✗ | ✗ |"
    assert len(rows[0].split("|")) == len(tables.HEAD.split("|"))


def test_no_point_yet(tmp_path):
    assert "No point done yet" in tables.render(tables.load_points(tmp_path), "POINTS")


def test_the_plan_puts_the_departures_first_and_checks_the_grid():
    plan = points.plan_points(None)
    assert plan[:3] == [("displacement", "0.0215", "amplitude=0.0215_dt=0.1"),
                        ("momentum", "0.0215", "amplitude=0.0215_dt=0.1"),
                        ("displacement", "0.0464", "amplitude=0.0464_dt=0.1")]
    assert len(plan) == 20 and plan[-1] == ("momentum", "10", "amplitude=10_dt=0.05")
    assert points.plan_points("displacement:0.1 momentum:1.0 momentum:1") == [
        ("displacement", "0.1", "amplitude=0.1_dt=0.1"), ("momentum", "1", "amplitude=1_dt=0.1")]
    for bad, needle in (("displacement:0.3", "0.3 is not an amplitude of the grid"),
                        ("sideways:1", "KIND one of displacement, momentum"), ("", "at least one")):
        with pytest.raises(points.PointError, match=needle):
            points.plan_points(bad)


def test_the_wall_time_is_the_run_file_s_own(tmp_path):
    from conftest import small_spec
    from granular_cli import run, spec_from_dict

    out = tmp_path / "a.nc"
    spec = spec_from_dict(small_spec(**{"ensemble.realizations": 2}))
    t0 = time.perf_counter()
    run(spec, output=out, n_jobs=1, progress=False)
    took = time.perf_counter() - t0
    got = points.wall_of(out)
    assert got["computed"] == 2 and 0 < got["wall_s"] <= took
    grown = spec_from_dict(small_spec(**{"ensemble.realizations": 3}))
    run(grown, output=out, n_jobs=1, progress=False)  # two reused, one computed
    assert points.wall_of(out)["computed"] == 1


def test_the_wall_time_of_an_older_file_is_the_last_run_that_wrote_it(tmp_path):
    log = tmp_path / "p.log"
    assert points.wall_of(tmp_path / "p.nc") == {"wall_s": None, "computed": None}
    log.write_text("wrote r/a.nc: 16 realizations in 3.5 s, dt 0.1, ...\n"
                   "r/a.nc: already complete for this spec, nothing to do\n"
                   "wrote r/a.nc: 100 realizations (60 from the checkpoint) in 12.0 s, dt 0.1\n")
    assert points.wall_of(tmp_path / "p.nc") == {"wall_s": 12.0, "computed": 40}


@pytest.mark.parametrize("survivors,nan_m2", [(3, False), (0, False), (4, True)])
def test_too_few_survivors_for_a_band_record_the_blow_ups_alone(tmp_path, survivors, nan_m2):
    """fput3 after a kick of 4.64: 99 of 100 realizations ran away; the one left is no band
    (a bootstrap band needs 4), so the point records the blow-ups and writes no analysis.  A
    realization whose m2 is not finite counts as lost, as in the analysis (4 unflagged, one
    of them NaN: 3 left)."""
    import numpy as np
    import xarray as xr

    R = 6
    blow = np.full(R, 5.0)
    blow[:survivors] = np.nan
    m2 = np.ones((R, 3))
    if nan_m2:
        m2[0, 2] = np.nan
    run = tmp_path / "run.nc"
    xr.Dataset({"blow_up_time": ("realization", blow), "m2": (("realization", "time"), m2)},
               coords={"realization": np.arange(R), "time": [0.0, 1.0, 2.0]}).to_netcdf(run)
    dest = tmp_path / "analysis" / "a_analysis.nc"
    entry = points.model_entry(run, dest, 200)
    assert entry == {"realizations": 6, "blown_up": 6 - survivors, "beta": None,
                     "beta_ci": None, "pstar": None, "pstar_se": None, "analysis": None}
    assert not dest.parent.exists()


def test_four_survivors_are_analyzed(tmp_path, monkeypatch):
    """The least a bootstrap band needs (4 realizations) is analyzed, over the survivors."""
    import numpy as np
    import xarray as xr

    import granular_cli.api

    R = 6
    blow = np.full(R, 5.0)
    blow[:4] = np.nan
    run = tmp_path / "run.nc"
    xr.Dataset({"blow_up_time": ("realization", blow),
                "m2": (("realization", "time"), np.ones((R, 3)))},
               coords={"realization": np.arange(R), "time": [0.0, 1.0, 2.0]}).to_netcdf(run)
    calls = []

    def fake(runs, output, params):
        calls.append((runs, output, params.n_bootstrap))
        a = xr.Dataset({"participation_star": ((), 12.5, {"standard_error": 0.5})},
                       attrs={"beta_last": 1.25, "beta_last_ci_low": 1.0,
                              "beta_last_ci_high": 1.5})
        return [(output, a)]

    monkeypatch.setattr(granular_cli.api, "analyze_files", fake)
    dest = tmp_path / "analysis" / "a_analysis.nc"
    entry = points.model_entry(run, dest, 200)
    assert calls == [([run], dest, 200)]
    assert entry == {"realizations": 6, "blown_up": 2, "beta": 1.25, "beta_ci": [1.0, 1.5],
                     "pstar": 12.5, "pstar_se": 0.5, "analysis": str(dest)}


@pytest.mark.parametrize("args,expected", [
    (["-j", "2", "--quick"], "quick=1 runs=1 only=- rest=[-j][2]"),
    (["--quick", "--only", "momentum_", "--figures-only"], "quick=1 runs=0 only=momentum_ rest="),
    (["-j", "2", "--", "--quick", "--only", "x"],
     "quick=0 runs=1 only=- rest=[-j][2][--quick][--only][x]"),
    ([], "quick=0 runs=1 only=- rest="),
])
def test_the_study_options_come_in_any_order(args, expected):
    """scripts/lib_reproduce.sh: the studies' options anywhere before `--`, the rest in order
    for `granchain run` (`reproduce_models.sh -j 2 --quick` is the quick study)."""
    import subprocess

    script = ('source scripts/lib_reproduce.sh; only=-; parse_study_options "$@"; '
              'printf "quick=%s runs=%s only=%s rest=" "$quick" "$runs" "$only"; '
              'for a in "${REST[@]}"; do printf "[%s]" "$a"; done')
    out = subprocess.run(["bash", "-c", script, "bash", *args], cwd=SCRIPTS.parent,
                         capture_output=True, text=True, check=True).stdout
    assert out == expected


figure = _load("models_figure")


def test_the_figure_series_by_hand(tmp_path):
    """scripts/models_figure.py from P1 (u = 0.1) and P2 (u = 1) alone: fput3 ran away at 1
    (a ×, no point), fput4's u = 1 is hollow (2 blown up), harmonic's Δ<P>*/<P>* at 0.1 is
    (9.5 - 10) / 10 = -5% with the band [-0.98, -0.1] / 10; Hertz has no paired band."""
    import math

    pts = [P2, P1]  # any order: the series go by u
    f3 = figure.series(pts, "displacement", "fput3")
    assert f3["u"] == [0.1] and f3["ran_away"] == [1.0]
    f4 = figure.series(pts, "displacement", "fput4")
    assert f4["u"] == [0.1, 1.0] and f4["partial"] == [False, True] and f4["ran_away"] == []
    h = figure.series(pts, "displacement", "harmonic")
    assert h["rel"][0] == pytest.approx(-0.05)
    assert (h["rel_lo"][0], h["rel_hi"][0]) == pytest.approx((-0.098, -0.01))
    assert (h["lo"][0], h["beta"][0], h["hi"][0]) == pytest.approx((0.6, 0.7, 0.8))
    hz = figure.series(pts, "displacement", "hertz")
    assert hz["u"] == [0.1, 1.0] and all(math.isnan(r) for r in hz["rel"])
    assert figure.series(pts, "momentum", "fput4")["u"] == []
    out = tmp_path / "f.png"
    assert figure.main([str(_write(tmp_path, P1, P2)), "-o", str(out)]) == 0
    assert out.stat().st_size > 10_000
    # nothing done yet: no figure and no failure of the study (its script runs under set -e)
    assert figure.main([str(tmp_path / "none"), "-o", str(tmp_path / "g.png")]) == 0
    assert not (tmp_path / "g.png").exists()
    # a band left null (no paired band) is NaN, not a crash; a kind with no point has a figure
    bare = {**P1, "models": {**P1["models"], "fput4": _model(
        {**_paired((-0.01, 0.01), 10.0, (-0.05, 0.05)), "pstar_diff_ci": [None, None]})}}
    s = figure.series([bare], "displacement", "fput4")
    assert s["u"] == [0.1] and math.isnan(s["rel"][0]) and math.isnan(s["rel_lo"][0])
    figure.draw([{**bare, "kind": "momentum"}], tmp_path / "h.png")
    assert (tmp_path / "h.png").exists()


def test_a_point_file_needs_bootstrap_bands(tmp_path, capsys):
    assert points.main(["write", str(tmp_path), "momentum", "1", "--analysis", str(tmp_path),
                        "-o", str(tmp_path), "--bootstrap", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--bootstrap must be at least 1 (got 0)" in err


@pytest.mark.parametrize("args,err", [
    (["--only"], "error: --only needs a PATTERN (got nothing)\n"),
    (["--only", "--quick"], "error: --only needs a PATTERN (got --quick)\n"),
    (["--figures-only", "--quik"], "error: --figures-only runs nothing, so these arguments "
     "have no use: --quik (the study's options: --quick, --figures-only, --only PATTERN and "
     "the script's own)\n"),
])
def test_a_study_option_without_its_value_is_refused(args, err):
    import subprocess

    script = 'source scripts/lib_reproduce.sh; parse_study_options "$@"; echo parsed'
    r = subprocess.run(["bash", "-c", script, "bash", *args], cwd=SCRIPTS.parent,
                       capture_output=True, text=True)
    assert (r.returncode, r.stdout, r.stderr) == (2, "", err)


def test_the_committed_tables_are_those_of_the_committed_points():
    """docs/models/tables.md is scripts/models_tables.py of docs/models/points (all twenty
    points: both kinds at the ten amplitudes), and the measured cheapest model equals the
    decision table at both tolerances, as docs/MODELS.md says."""
    root = SCRIPTS.parent
    pts = tables.load_points(root / "docs/models/points")
    assert sorted((p["kind"], p["amplitude"]) for p in pts) == sorted(
        (k, u) for k in tables.KINDS
        for u in (0.01, 0.0215, 0.0464, 0.1, 0.215, 0.464, 1, 2.15, 4.64, 10))
    text = (root / "docs/models/tables.md").read_text()
    assert tables.render(pts, "docs/models/points") == text
    differs = [line for line in text.splitlines() if "differs:" in line]
    assert len(differs) == 2 and all(line.endswith("differs: nowhere.") for line in differs)


def test_the_models_page_quotes_the_point_files():
    """Every row of docs/MODELS.md's point-by-point table (kind, u, model: Δβ and Δ<P>*/<P>*
    with their paired bands, the two marks, the speed-up) as the point files give it."""
    import re

    root = SCRIPTS.parent
    pts = {(p["kind"], p["amplitude"]): p for p in tables.load_points(root / "docs/models/points")}
    row = re.compile(r"\| (displacement|momentum) \| ([0-9.]+) \| (fput4|fput3|harmonic) \| "
                     r"(.*?) \| (.*?) \| ([✓✗]) \| ([✓✗]) \| (.*?) \|$")

    def band(v, b):
        return f"{v:+.3f} [{b[0]:+.3f}, {b[1]:+.3f}]".replace("-", "−")

    seen = set()
    for line in (root / "docs/MODELS.md").read_text().splitlines():
        m = row.match(line.strip())
        if not m:
            continue
        kind, u, model, d_beta, d_p, m1, m2, speed = m.groups()
        p = pts[(kind, float(u))]
        e = p["models"][model]
        c = e["paired"]
        assert [m1, m2] == ["✓" if tables.agrees(e, t) else "✗" for t in tables.TOLERANCES]
        if c is None:
            assert d_beta.endswith("ran away") and speed == "–", line
        else:
            rel, rel_ci = tables.pstar_rel(c)
            assert d_beta.rstrip("†") == band(c["diff_last"], c["diff_last_ci"]), line
            assert d_p.rstrip("†") == band(rel, rel_ci), line
            assert speed.rstrip("*†") == f"{tables.speedup(p, model):.2f}×", line
        seen.add((kind, float(u), model))
    assert len(seen) == 60  # the twenty points, three models each


def test_the_stated_wall_time_is_the_sum_of_the_point_files():
    root = SCRIPTS.parent
    hours = sum(e.get("wall_s") or 0.0 for p in tables.load_points(root / "docs/models/points")
                for e in p["models"].values()) / 3600
    said = f"{hours:.1f} h"
    assert said == "4.4 h"
    assert f"{said} of wall time on 2 cores" in (root / "docs/MODELS.md").read_text()
    assert f"{said} of 2 cores" in (root / "scripts/reproduce_models.sh").read_text()
