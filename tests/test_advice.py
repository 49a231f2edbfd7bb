"""The model a scene requires (granular_cli/estimates/advice.py): the decision table and the speed-ups
of docs/MODELS.md, read there and compared with the module; its rows by hand; what
`granchain status` prints."""

import re
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from conftest import small_spec
from granular_cli import spec_from_dict
from granular_cli.advice import (CHEAPEST_FIRST, DECISION, SPEEDUP, TOLERANCES, advice_lines,
                                 advise, models_at)
from granular_cli.cli import main

MODELS_MD = Path(__file__).resolve().parent.parent / "docs" / "MODELS.md"


def _table_after(text: str, marker: str) -> list[list[str]]:
    """The cells of the body rows of the first Markdown table after ``marker`` (indented
    tables too: the decision table sits in a list item)."""
    lines = text[text.index(marker):].splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.strip().startswith("|"))
    rows = []
    for ln in lines[start:]:
        if not ln.strip().startswith("|"):
            break
        rows.append([c.strip() for c in ln.strip().strip("|").split("|")])
    return rows[2:]  # past the header and the |---| rule


def _bounds(cell: str) -> tuple[float, float]:
    """(lowest amplitude, inclusive; the next row's, exclusive) of a first cell."""
    cell = cell.split("(")[0].strip()
    for pattern, lo, hi in ((r"u < ([\d.]+)", None, 1), (r"([\d.]+) ≤ u < ([\d.]+)", 1, 2),
                            (r"u ≥ ([\d.]+)", 1, None)):
        m = re.fullmatch(pattern, cell)
        if m:
            return (float(m.group(lo)) if lo else 0.0,
                    float(m.group(hi)) if hi else float("inf"))
    raise AssertionError(f"decision table row of docs/MODELS.md not understood: {cell!r}")


def test_the_decision_table_of_models_md_is_the_module_s():
    rows = _table_after(MODELS_MD.read_text(), "**Decision table**")
    assert len(rows) == len(DECISION)
    bounds = [_bounds(r[0]) for r in rows]
    # contiguous: each row holds from its amplitude up to the next row's
    assert all(a[1] == b[0] for a, b in zip(bounds, bounds[1:])) and bounds[-1][1] == float("inf")
    assert [(lo, *r[1:5]) for (lo, _), r in zip(bounds, rows)] == list(DECISION)
    assert len(rows[0]) == 5  # the amplitude and two columns per kind


def test_the_speed_ups_of_models_md_are_the_module_s():
    rows = _table_after(MODELS_MD.read_text(), "### The cost, at the paper's scale")
    doc = {r[0]: float(r[2].rstrip("×")) for r in rows}
    assert doc == SPEEDUP == {"hertz": 1.0, "fput4": 1.92, "fput3": 2.07, "harmonic": 3.53}


def test_the_tolerances_and_the_cost_order():
    assert TOLERANCES == ((0.01, 0.02), (0.05, 0.10))
    assert CHEAPEST_FIRST == ("harmonic", "fput3", "fput4", "hertz")
    # the cheaper a model, the faster (the order the advice takes)
    assert sorted(SPEEDUP, key=SPEEDUP.get, reverse=True) == list(CHEAPEST_FIRST)


@pytest.mark.parametrize("u,displacement,momentum", [
    (0.001, ("harmonic", "harmonic"), ("harmonic", "harmonic")),
    (0.0199, ("harmonic", "harmonic"), ("harmonic", "harmonic")),
    (0.02, ("fput3", "harmonic"), ("harmonic", "harmonic")),
    (0.0215, ("fput3", "harmonic"), ("harmonic", "harmonic")),  # the stated scale
    (0.0299, ("fput3", "harmonic"), ("harmonic", "harmonic")),
    (0.03, ("fput3", "fput3"), ("harmonic", "harmonic")),
    (0.0464, ("fput3", "fput3"), ("harmonic", "harmonic")),  # the stated scale
    (0.0699, ("fput3", "fput3"), ("harmonic", "harmonic")),
    (0.07, ("fput3", "fput3"), ("fput3", "harmonic")), (0.1, ("fput3", "fput3"), ("fput3", "harmonic")),
    (0.1499, ("fput3", "fput3"), ("fput3", "harmonic")),
    (0.15, ("fput4", "fput3"), ("fput4", "fput3")),
    (0.215, ("fput4", "fput3"), ("fput4", "fput3")),  # the stated scale
    (0.2999, ("fput4", "fput3"), ("fput4", "fput3")),
    (0.3, ("hertz", "fput3"), ("fput4", "fput3")),
    (0.464, ("hertz", "fput3"), ("fput4", "fput3")),  # the stated scale
    (0.6999, ("hertz", "fput3"), ("fput4", "fput3")),
    (0.7, ("hertz", "hertz"), ("hertz", "hertz")), (2.15, ("hertz", "hertz"), ("hertz", "hertz")),
    (100.0, ("hertz", "hertz"), ("hertz", "hertz"))])
def test_the_rows_by_hand(u, displacement, momentum):
    assert models_at("displacement", u) == displacement
    assert models_at("momentum", u) == momentum


def _spec(**over):
    return spec_from_dict(small_spec(**over))


def test_no_advice_outside_the_measured_scene():
    for over, why in (({"chain.alpha": 3.0}, "α = 3"),
                      ({"chain.precompression": False}, "F = 0"),
                      ({"excitation.kind": "mode", "excitation.mode": 2}, "a mode excitation"),
                      ({"excitation.amplitude": -0.1}, "a negative amplitude (-0.1)")):
        s = _spec(**over)
        assert advise(s) is None
        lines, warnings = advice_lines(s)
        assert warnings == [] and len(lines) == 1
        assert lines[0].startswith(f"model: no measured advice for {why} ") and "MODELS.md" in lines[0]


def test_what_the_advice_says_for_each_model():
    a = advise(_spec(**{"excitation.amplitude": 0.1, "excitation.kind": "momentum"}))
    assert (a.kind, a.amplitude, a.models, a.model) == ("momentum", 0.1, ("fput3", "harmonic"),
                                                       "hertz")
    assert a.departs() == []
    line = a.line()
    assert "u̇ = 0.1 (momentum" in line and "fput3 (2.07× faster) within 0.01 in β" in line
    assert "harmonic (3.53× faster) within 0.05 / 10%" in line and "docs/MODELS.md" in line
    # hertz agrees, fput3 would too at 2.07 / 1 the speed
    assert "fput3 would too, 2.07× faster" in a.verdict()
    # fput4 (1.92x) against fput3 (2.07x): 2.07 / 1.92 = 1.078
    fput4 = advise(_spec(**{"model": "fput4", "excitation.amplitude": 0.025}))
    assert "fput3 would too, 1.08× faster" in fput4.verdict()
    # fput3 is the cheapest within 0.01 / 2%; within 0.05 / 10% harmonic: 3.53 / 2.07 = 1.705
    fput3 = advise(_spec(**{"model": "fput3", "excitation.amplitude": 0.025}))
    assert "cheapest that agrees within 0.01 / 2%" in fput3.verdict()
    assert "harmonic would do, 1.71× faster" in fput3.verdict()
    # harmonic is cheaper than fput3: it departs at the first tolerance only
    harm = advise(_spec(**{"model": "harmonic", "excitation.amplitude": 0.025}))
    assert harm.departs() == [0]
    assert "(it agrees within 0.05 / 10%): use fput3 for 0.01 / 2%" in harm.verdict()
    # at u = 0.25 harmonic departs at both: fput4 for the first, fput3 for the second
    harm = advise(_spec(**{"model": "harmonic", "excitation.amplitude": 0.25}))
    assert harm.departs() == [0, 1]
    assert "beyond both tolerances: use fput4 for 0.01 / 2%, fput3 for 0.05 / 10%" in harm.verdict()
    lines, warnings = advice_lines(_spec(**{"model": "fput3", "excitation.amplitude": 0.1}))
    assert warnings == [] and "fput3, this spec's model, is the cheapest that agrees at both" \
        in lines[1]


def _write(tmp_path, d, name="s.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


def _status(tmp_path, d):
    return CliRunner().invoke(main, ["status", str(_write(tmp_path, d)), "--no-calibrate",
                                     "-o", str(tmp_path / "out")])


def test_status_names_the_model_the_scene_requires(tmp_path):
    res = _status(tmp_path, small_spec(**{"excitation.amplitude": 0.1}))
    assert res.exit_code == 0, res.output
    lines = [ln for ln in res.stdout.splitlines() if ln.startswith(("model:", "  hertz,"))]
    assert lines == [
        "model: at u = 0.1 (displacement, α = 2, F > 0) the cheapest that agrees with Hertz is "
        "fput3 (2.07× faster) within 0.01 in β and 2% in ⟨P⟩*, fput3 (2.07× faster) within "
        "0.05 / 10% (docs/MODELS.md; speed-ups of the paper-scale point, u = 0.1)",
        "  hertz, this spec's model, agrees; fput3 would too, 2.07× faster"]
    assert "warning" not in res.stderr


def test_status_says_when_the_spec_s_model_is_the_cheapest(tmp_path):
    res = _status(tmp_path, small_spec(**{"model": "harmonic", "excitation.amplitude": 0.01}))
    assert res.exit_code == 0, res.output
    # what the law is, in its own words, before the advice
    assert "law: harmonic: the linearized chain K (u_{n-1} - u_n) (Eq. 5)\nmodel: " in res.stdout
    assert "  harmonic, this spec's model, is the cheapest that agrees at both" in res.stdout
    assert "warning" not in res.stderr


def test_status_advises_per_kind_of_excitation(tmp_path):
    """At u = 0.0464 the harmonic chain serves a kick at both tolerances, not a displacement."""
    d = small_spec(**{"model": "harmonic", "excitation.amplitude": 0.0464})
    kick = _status(tmp_path, {**d, "excitation": {"kind": "momentum", "amplitude": 0.0464}})
    assert kick.exit_code == 0, kick.output
    assert "  harmonic, this spec's model, is the cheapest that agrees at both" in kick.stdout
    assert "warning" not in kick.stderr
    push = _status(tmp_path, d)
    assert push.exit_code == 0, push.output
    assert "warning: model harmonic departs from Hertz at this amplitude beyond both " \
           "tolerances: use fput3 (docs/MODELS.md)" in push.stderr


def test_status_warns_of_a_model_cheaper_than_the_advice(tmp_path):
    res = _status(tmp_path, small_spec(**{"model": "harmonic", "excitation.amplitude": 0.1}))
    assert res.exit_code == 0, res.output
    assert res.stderr.strip().splitlines() == [
        "warning: model harmonic departs from Hertz at this amplitude beyond both tolerances: "
        "use fput3 (docs/MODELS.md)"]
    res = _status(tmp_path, small_spec(**{"model": "fput4", "excitation.amplitude": 1.0}))
    assert "warning: model fput4 departs from Hertz at this amplitude beyond both " \
        "tolerances: use hertz" in res.stderr


def test_status_says_no_measured_advice_exists(tmp_path):
    for over, why in (({"chain.alpha": 1.5}, "α = 1.5"),
                      ({"chain.precompression": False}, "F = 0"),
                      ({"excitation.kind": "mode", "excitation.mode": 3}, "a mode excitation")):
        res = _status(tmp_path, small_spec(**over))
        assert res.exit_code == 0, res.output
        model = [ln for ln in res.stdout.splitlines() if ln.startswith("model:")]
        assert len(model) == 1 and model[0].startswith(f"model: no measured advice for {why} ")


def test_status_of_a_sweep_advises_point_by_point(tmp_path):
    d = small_spec(**{"model": "fput3"})
    d["sweep"] = {"excitation.amplitude": [0.01, 0.5], "chain.alpha": [2.0, 3.0]}
    res = _status(tmp_path, d)
    assert res.exit_code == 0, res.output
    out = res.stdout.splitlines()
    assert any(ln.startswith("amplitude=0.01_alpha=2: model: at u = 0.01 ") for ln in out)
    assert "  fput3, this spec's model, agrees; harmonic would too, 1.71× faster" in out
    # α = 3: one line for both points
    assert sum(ln.startswith("model: no measured advice for α = 3 ") for ln in out) == 1
    # u = 0.5 needs hertz within 0.01 / 2%: the point's name leads its warning
    assert res.stderr.strip().splitlines() == [
        "warning: amplitude=0.5_alpha=2: model fput3 departs from Hertz at this amplitude beyond "
        "0.01 in β / 2% in ⟨P⟩* (it agrees within 0.05 / 10%): use hertz for 0.01 / 2% "
        "(docs/MODELS.md)"]


def test_the_advice_is_in_the_public_api():
    import granular_cli as gc

    assert gc.advise(_spec(**{"excitation.amplitude": 0.2})).models == ("fput4", "fput3")
    assert gc.advice_lines is advice_lines


def test_an_fput_model_past_its_runaway_amplitude_is_told_so():
    """From u = 1.2 (fput4) and 1.7 (fput3), docs/STABILITY.md's smallest thresholds, the
    warning adds that the realizations may run away; below them it does not."""
    from granular_cli.advice import RUNAWAY

    assert RUNAWAY == {"fput4": 1.2, "fput3": 1.7}
    text = (Path(__file__).resolve().parent.parent / "docs/STABILITY.md").read_text()
    assert "keep the amplitude well below 1.2 (`fput4`) or 1.7 (`fput3`)" in " ".join(text.split())
    clause = "its realizations may run away past the potential's barrier (docs/STABILITY.md)"
    for model, u, told in (("fput4", 1.19, False), ("fput4", 1.2, True), ("fput3", 1.2, False),
                           ("fput3", 1.7, True), ("fput3", 4.64, True), ("harmonic", 10, False)):
        a = advise(_spec(**{"model": model, "excitation.amplitude": u,
                            "excitation.kind": "momentum"}))
        v = a.verdict()
        assert v.startswith(f"model {model} departs from Hertz at this amplitude beyond both "
                            "tolerances: use hertz (docs/MODELS.md)"), v
        assert (f"; from {RUNAWAY.get(model, 0):g} {clause}" in v) == told, v
