"""docs/scenes/tables.md is what scripts/scenes_tables.py makes of the committed analysis files,
and docs/SCENES.md quotes those tables."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
A = ROOT / "docs" / "scenes" / "analysis"


@pytest.mark.skipif(not A.exists(), reason="the committed analysis files are not here")
def test_the_scenes_tables_come_from_the_committed_analysis_files():
    made = subprocess.run([sys.executable, str(ROOT / "scripts" / "scenes_tables.py"), str(A),
                           str(ROOT / "docs" / "scenes" / "wall_times.txt")],
                          capture_output=True, text=True, check=True).stdout
    assert made.strip() == (ROOT / "docs" / "scenes" / "tables.md").read_text().strip()
    doc = (ROOT / "docs" / "SCENES.md").read_text()
    for line in made.splitlines():  # every row of (a) and (c) is quoted in SCENES.md
        if line.startswith("| displacement") or line.startswith("| momentum") or \
                (line.startswith("| 0") and "±" in line):
            assert line in doc, line
