import numpy as np
import pytest

from granular_cli import spec_from_dict
from granular_cli.sweep import set_dotted


def small_spec(**over):
    """A small, fast spec; ``over`` maps dotted keys to values."""
    d = {
        "model": "hertz",
        "chain": {"N": 200, "alpha": 2.0, "precompression": True},
        "excitation": {"kind": "displacement", "amplitude": 1.0},
        "ensemble": {"realizations": 3, "seed": 7},
        "integration": {"method": "SABA2C", "dt": 0.1, "t_max": 50.0},
        "output": {"path": "run.nc", "points_per_decade": 20},
    }
    for key, val in over.items():
        set_dotted(d, key, val)
    return d


@pytest.fixture
def make_spec():
    def _make(**over):
        return spec_from_dict(small_spec(**over))
    return _make


class StopAt:
    """An in-memory Resumable (realization.Resumable): stops at its k-th look at the stop
    request (k None: never), saving the state; restores the state it holds (``state``, or the
    one it saved: the same object resumes a run it stopped, and never stops it again)."""

    def __init__(self, k=None, state=None):
        self.k, self.state, self.looks = k, state, 0

    def restore(self):
        return self.state

    def stop_requested(self):
        self.looks += 1
        return self.looks == self.k

    def save_due(self):
        return False

    def save(self, state):
        self.state = {k: np.array(v, copy=True) for k, v in state.items()}


def paper_chain(radii, alpha, precompression=True):
    """The independent references' chain, from its radii by the paper's formulas in
    normalized units (docs/MODEL.md §2), not granchain's code: R~ = (alpha + 1) R / 2,
    r = R / R~, a = sqrt(2 r r' / (r + r')) per contact 1..N+1, A' = a / 6,
    delta' = a^(-2/3) (0 without precompression), m' = r^3 of beads 1..N.  (A', delta', m')."""
    r = np.asarray(radii) / ((alpha + 1.0) / 2.0)
    a = np.sqrt(2.0 * r[:-1] * r[1:] / (r[:-1] + r[1:]))
    return a / 6.0, (a ** (-2.0 / 3.0) if precompression else np.zeros(a.size)), r[1:-1] ** 3
