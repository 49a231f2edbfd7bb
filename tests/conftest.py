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
