"""The worked examples of docs/DESIGN.md work as written: a new observable is one module."""

import numpy as np
import xarray as xr

from conftest import small_spec
from granular_cli import analysis, observe, run, spec_from_dict
from granular_cli.observe import Observable, Variable


class MaxShare(Observable):
    name = "max_share"
    schedule = "samples"

    def variables(self, spec):
        return (Variable("max_share", ("realization", "time"), "1",
                         "largest bead energy share max_n h_n"),)

    def shapes(self, spec, sched):
        return {"max_share": (sched.samples.size,)}

    def record(self, obs, out, j):
        out["max_share"][j] = obs.E.max() / obs.moments[0]

    @property
    def reducers(self):
        return (reduce_max_share,)


def reduce_max_share(ctx):
    v = ctx.ds["max_share"].values.mean(axis=0)
    return {"max_share_mean": (("time",), v, {"units": "1", "long_name": "<max_n h_n>"})}, {}, {}


def test_a_new_observable_is_one_module_written_checkpointed_and_reduced(tmp_path, monkeypatch):
    monkeypatch.setattr(observe, "ROWS", (*observe.ROWS, MaxShare()))  # one new entry
    spec = spec_from_dict(small_spec(**{"ensemble.realizations": 4}))
    out = run(spec, output=tmp_path / "r.nc", n_jobs=1, progress=False).path
    with xr.open_dataset(out) as ds:
        assert ds["max_share"].attrs["long_name"] == "largest bead energy share max_n h_n"
        h_max = ds["max_share"].values
        P = ds["participation"].values
        # sum h_n^2 <= max h_n * sum h_n = max h_n, so P >= 1 / max h_n; h_n0(0) is all of it
        assert np.all(P * h_max >= 1 - 1e-12)
        assert np.all(h_max >= ds["center_energy"].values - 1e-15)
        assert np.all(h_max <= 1 + 1e-15)
        a = analysis.analyze(ds, analysis.AnalysisParams(n_bootstrap=0))
    np.testing.assert_array_equal(a["max_share_mean"].values, h_max.mean(axis=0))


def test_the_user_guide_layout_lists_every_module_and_script():
    from pathlib import Path
    root = Path(__file__).parent.parent
    text = (root / "docs" / "USER_GUIDE.md").read_text()
    start = text.index("\n## Layout\n")
    layout = text[start:text.index("\n## ", start + 1)]
    modules = [p.name for p in (root / "granular_cli").glob("*.py") if not p.name.startswith("_")]
    scripts = [p.name for p in (root / "scripts").iterdir() if p.suffix in (".py", ".sh")]
    missing = [m for m in modules + scripts if m not in layout]
    assert not missing, f"not in the user guide's layout: {missing}"
