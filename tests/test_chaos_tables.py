"""docs/chaos/tables.md is what scripts/chaos_tables.py makes of the committed analysis files,
and docs/CHAOS.md's GALI table quotes its numbers."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
A = ROOT / "docs" / "chaos" / "analysis"


@pytest.mark.skipif(not A.exists(), reason="the committed analysis files are not here")
def test_the_chaos_tables_come_from_the_committed_analysis_files():
    made = subprocess.run([sys.executable, str(ROOT / "scripts" / "chaos_tables.py"), str(A)],
                          capture_output=True, text=True, check=True).stdout
    assert made.strip() == (ROOT / "docs" / "chaos" / "tables.md").read_text().strip()
    doc = " ".join((ROOT / "docs" / "CHAOS.md").read_text().split()).replace("−", "-")
    # every GALI row's log10 GALI_2 band and its GALI_8 decade slopes are quoted in CHAOS.md
    rows = [ln for ln in made.splitlines() if ln.count("|") == 10 and "GALI" not in ln
            and not ln.startswith("|---")]
    assert len(rows) == 7
    for ln in rows:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        band = re.match(r"(-?[\d.]+) \[(-?[\d.]+), (-?[\d.]+)\]", cells[3]).groups()
        assert f"{band[0]} [{band[1]}, {band[2]}]" in doc, ln
        assert cells[7] in doc, ln  # the largest order's slopes to 10^2 / 300 / 10^3
