"""The README is a short door to the user guide; the docs' tables render whole, their links
resolve, and the repository speaks of the software only."""

import re
import subprocess
import typing
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
GUIDE = ROOT / "docs" / "USER_GUIDE.md"
SET_UP = ('python -m pip install . && granchain run configs/quickstart.yaml',
          'python -m pip install -e ".[test]" && python -m pytest -q')


def _tracked():
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        pytest.skip("not a git checkout")
    return [f for f in out.stdout.splitlines() if (ROOT / f).is_file()]


# -- the README -------------------------------------------------------------------------------

def test_readme_is_at_most_200_lines():
    n = len(README.read_text().splitlines())
    assert n <= 200, f"README.md has {n} lines; at most 200 (the rest goes to docs/USER_GUIDE.md)"


def test_readme_has_both_set_up_commands_on_its_first_screen():
    first = README.read_text().splitlines()[:25]
    for cmd in SET_UP:
        assert any(line.strip() == cmd for line in first), f"not in README.md lines 1-25: {cmd}"


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert SET_UP[1].split(" && ")[1] in ci and 'python -m pip install -e ".[test]"' in ci


# -- the spec-key table -----------------------------------------------------------------------

def table_blocks(text: str) -> list[list[str]]:
    """The runs of consecutive table lines (lines starting with '|') of a Markdown text."""
    blocks, block = [], []
    for line in text.splitlines():
        if line.startswith("|"):
            block.append(line)
        elif block:
            blocks.append(block)
            block = []
    if block:
        blocks.append(block)
    return blocks


def headerless_key_rows(text: str) -> list[str]:
    """Key rows (``| `key` | ...``) in a block without a header row and a |---| rule: Markdown
    renders such a block as text, not as part of the table above it."""
    bad = []
    for block in table_blocks(text):
        has_header = (len(block) >= 2 and not block[0].startswith("| `")
                      and re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", block[1].strip()))
        if not has_header:
            bad += [row for row in block if row.startswith("| `")]
    return bad


def spec_section(text: str) -> str:
    start = text.index("\n## Run spec keys\n")
    return text[start:text.index("\n## ", start + 1)]


def test_headerless_key_rows_finds_rows_split_off_by_a_blank_line():
    whole = "| key | default |\n|---|---|\n| `a` | 1 |\n| `b` | 2 |\n"
    split = "| key | default |\n|---|---|\n| `a` | 1 |\n\n| `b` | 2 |\n"
    assert headerless_key_rows(whole) == []
    assert headerless_key_rows(split) == ["| `b` | 2 |"]


def _spec_keys():
    import pydantic

    from granular_cli.spec import RunSpec

    def walk(model, prefix=""):
        for name, field in model.model_fields.items():
            kinds = [a for a in typing.get_args(field.annotation) if isinstance(a, type)]
            sub = [k for k in kinds or [field.annotation]
                   if isinstance(k, type) and issubclass(k, pydantic.BaseModel)]
            if sub:
                yield from walk(sub[0], f"{prefix}{name}.")
            else:
                yield prefix + name

    return set(walk(RunSpec))


def test_user_guide_spec_keys_are_one_table_with_every_key():
    section = spec_section(GUIDE.read_text())
    assert headerless_key_rows(section) == [], "a blank line splits the spec-key table"
    tables = [b for b in table_blocks(section) if any(r.startswith("| `") for r in b)]
    assert len(tables) == 1, f"{len(tables)} spec-key tables; one is asked"
    listed = set(re.findall(r"^\| `([\w.]+)` \|", "\n".join(tables[0]), re.M))
    keys = _spec_keys()
    assert keys <= listed, f"spec keys not in the table: {sorted(keys - listed)}"
    assert "sweep" in listed


# -- links ------------------------------------------------------------------------------------

def anchor(heading: str) -> str:
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces to '-'."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def anchors(path: Path) -> set[str]:
    text = re.sub(r"```.*?```", "", path.read_text(), flags=re.S)
    return {anchor(h) for h in re.findall(r"^#+ (.+)$", text, re.M)}


def test_anchor_follows_github():
    assert anchor("Output (netCDF, CF-1.10)") == "output-netcdf-cf-110"
    assert anchor("Long runs: checkpoints, resume, memory") == \
        "long-runs-checkpoints-resume-memory"


def _doc_files():
    return [README, *sorted((ROOT / "docs").rglob("*.md"))]


def test_every_relative_link_of_the_docs_resolves():
    link = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
    broken = []
    for doc in _doc_files():
        text = re.sub(r"```.*?```", "", doc.read_text(), flags=re.S)
        for i, line in enumerate(text.splitlines(), 1):
            for target in link.findall(line):
                if re.match(r"[a-z]+:", target):  # http:, https:, mailto:
                    continue
                file, _, frag = target.partition("#")
                dest = (doc.parent / file).resolve() if file else doc
                if not dest.exists():
                    broken.append(f"{doc.relative_to(ROOT)}:{i}: {target} (no such file)")
                elif frag and dest.suffix == ".md" and frag not in anchors(dest):
                    broken.append(f"{doc.relative_to(ROOT)}:{i}: {target} (no such heading)")
    assert not broken, "\n".join(broken)


# -- the repository speaks of the software only ----------------------------------------------

def test_no_tracked_file_speaks_of_how_the_project_was_built():
    # apart, so that this file does not match itself
    words = re.compile(r"\b" + "sess" + r"ions?\b|\b" + "iss" + r"ue ?\d+", re.I)
    hits = []
    for f in _tracked():
        try:
            text = (ROOT / f).read_text()
        except UnicodeDecodeError:
            continue  # binary (figures)
        hits += [f"{f}:{i}: {line.strip()[:100]}" for i, line in enumerate(text.splitlines(), 1)
                 if words.search(line)]
    assert not hits, "\n".join(hits)


def test_the_lyapunov_default_is_the_one_the_docs_recommend():
    """docs/CHAOS.md says prefer random; the spec's default and the user guide's say random."""
    from granular_cli.observe.lyapunov import DEFAULT_INITIAL

    assert DEFAULT_INITIAL == "random"
    assert "Prefer `random`" in (ROOT / "docs" / "CHAOS.md").read_text()
    assert "| `observe.lyapunov.initial` | `random` |" in (ROOT / "docs" / "USER_GUIDE.md").read_text()


def test_every_included_config_is_a_valid_spec_or_sweep():
    """A user can run any file under configs/ (the models' sweeps included)."""
    from granular_cli.sweep import load_plan

    files = sorted((ROOT / "configs").rglob("*.yaml"))
    assert len(files) > 30
    for f in files:
        assert load_plan(f, None, {}).points, f


def test_the_user_guide_lists_every_run_file_variable():
    from granular_cli import observe

    text = (ROOT / "docs" / "USER_GUIDE.md").read_text()
    missing = [v for v in observe.all_variables() if f"`{v}`" not in text]
    assert not missing, f"variables the user guide does not list: {missing}"


def test_the_readme_counts_and_names_every_plot_kind():
    """The README's "one of N kinds" is the code's count (names.PLOT_KINDS), each kind named."""
    from granular_cli.names import PLOT_KINDS

    text = README.read_text()
    m = re.search(r"one of (\d+) kinds: (.*?)\)", text, re.S)
    assert m and int(m.group(1)) == len(PLOT_KINDS)
    assert re.findall(r"`(\w+)`", m.group(2)) == list(PLOT_KINDS)


def test_the_figure_constants_the_guide_states_are_the_code_s():
    from granular_cli.analysis.modes import FREQUENCY_BINS
    from granular_cli.plots.base import PLAIN_LOG_RANGE, RUN_LEGEND_INSIDE
    from granular_cli.plots.maps import PROFILE_DECADES, PROFILE_FLOOR_QUANTILE
    from granular_cli.plots.modes import MODE_SHARE_FLOOR
    from granular_cli.plots.spreading import PSTAR_DODGE

    guide = " ".join(GUIDE.read_text().split())
    assert "where their view lies within 10⁻³…10⁴" in guide and PLAIN_LOG_RANGE == (1e-3, 1e4)
    assert "a legend of more than 3 entries sits beside the axes" in guide
    assert RUN_LEGEND_INSIDE == 3
    assert "below the 2 % quantile" in guide and PROFILE_FLOOR_QUANTILE == 0.02
    assert "at most 14 decades below the top" in guide and PROFILE_DECADES == 14
    assert "by 6 % of the α spacing" in guide and PSTAR_DODGE == 0.06
    assert "no lower than 10⁻¹⁰" in guide and MODE_SHARE_FLOOR == 1e-10
    modes = " ".join((ROOT / "docs" / "MODES.md").read_text().split())
    assert "each of 60 equal bins" in modes and FREQUENCY_BINS == 60


def test_the_thresholds_the_docs_state_are_the_code_s():
    """Constants the docs state in words, each against the sentence that states it: a change
    of either fails here."""
    from granular_cli.analysis.fronts import FRONT_THRESHOLD, FRONT_WIDTH
    from granular_cli.analysis.modes import EQUIPARTITION_TOLERANCE
    from granular_cli.estimates.timestep import PILOT_T_MAX
    from granular_cli.interface import names
    from granular_cli.observe.dvd import ENERGY_FRONT_FRACTION
    from granular_cli.observe.status import BLOWUP_ENERGY_ERROR
    from granular_cli.observe.walls import WALL_FRACTION, WALL_SITES

    def text(name):
        return " ".join((ROOT / "docs" / name).read_text().split())

    assert "n_f − max(10, 0.1 n_f)" in text("ANALYSIS.md") and FRONT_WIDTH == 0.1
    assert "first reaches 10⁻⁶ of its maximum" in text("MODEL.md") and FRONT_THRESHOLD == 1e-6
    assert "e^{γ−1} (1 − 0.05)" in text("MODES.md") and EQUIPARTITION_TOLERANCE == 0.05
    assert "to t = min(t_max, 500)" in text("USER_GUIDE.md") and PILOT_T_MAX == 500.0
    assert "when the energy error passed 0.1" in text("USER_GUIDE.md")
    assert BLOWUP_ENERGY_ERROR == 0.1
    assert "E_n ≥ 10⁻¹² max E_n" in text("CHAOS.md") and ENERGY_FRONT_FRACTION == 1e-12
    assert ("`WALL_FRACTION` = 1e-8 of the energy within `WALL_SITES` = 5 beads"
            in text("DESIGN.md")) and (WALL_FRACTION, WALL_SITES) == (1e-8, 5)
    guide = text("USER_GUIDE.md")
    for code, name in ((0, "EXIT_OK"), (2, "EXIT_BAD_INPUT"), (3, "EXIT_RUN_FAILED"),
                       (4, "EXIT_BUSY"), (5, "EXIT_INTERRUPTED"), (6, "EXIT_STORAGE")):
        assert getattr(names, name) == code and f"| {code} |" in guide, name


def test_the_scene_constants_the_guide_states_are_the_code_s():
    from granular_cli.interface.chain_spec import BEAD_KINDS
    from granular_cli.observe.drive import MAX_FORCE_SAMPLES, SAMPLES_PER_PERIOD

    guide = " ".join(GUIDE.read_text().split())
    assert "16 samples per drive period (at most 4096)" in guide
    assert (SAMPLES_PER_PERIOD, MAX_FORCE_SAMPLES) == (16, 4096)
    assert "| `chain.beads.kind` | (absent: radii) | " + ", ".join(BEAD_KINDS) + " |" in guide


def test_the_gali_constants_the_docs_state_are_the_code_s():
    """docs/CHAOS.md and docs/USER_GUIDE.md state observe.gali's defaults (orders [2, 3],
    initial random, half_width 10), the orthonormalization every 10 time units, the
    threshold 1e-8 and the floor -300: each against its sentence."""
    from granular_cli.analysis.gali import GALI_THRESHOLD, LOG10_GALI_FLOOR
    from granular_cli.numerics.tangents import TangentSet
    from granular_cli.observe.gali import DEFAULT_INITIAL, DEFAULT_ORDERS, GaliSpec

    chaos = " ".join((ROOT / "docs" / "CHAOS.md").read_text().split())
    guide = " ".join(GUIDE.read_text().split())
    assert DEFAULT_ORDERS == (2, 3) and "`orders` (default [2, 3])" in chaos
    assert "| `observe.gali.orders` | [2, 3] |" in guide
    assert DEFAULT_INITIAL == "random" and "`initial` (default `random`)" in chaos
    assert "| `observe.gali.initial` | `random` |" in guide
    assert GaliSpec().half_width == 10 and "`half_width` (default 10)" in chaos
    assert TangentSet.check_time == 10.0 and "every `check_time` = 10 time units" in chaos
    assert GALI_THRESHOLD == 1e-8 and "the first sample where GALI_m < 10⁻⁸" in chaos
    assert LOG10_GALI_FLOOR == -300.0 and "log10 GALI there as −300" in chaos



def test_the_bootstrap_minimum_the_guide_states_is_the_code_s():
    from granular_cli.analysis.context import AnalysisParams

    guide = " ".join(GUIDE.read_text().split())
    assert "a band needs at least 4 realizations" in guide
    assert AnalysisParams().min_realizations_bootstrap == 4


def test_the_default_spread_is_the_guide_s():
    from granular_cli.interface.chain_spec import DEFAULT_ALPHA

    assert DEFAULT_ALPHA == 2.0 and "| `chain.alpha` | 2.0 |" in GUIDE.read_text()
