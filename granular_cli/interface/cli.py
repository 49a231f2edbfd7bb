"""The granchain command line: parse, validate, call the Python API (granular_cli.api)."""

from __future__ import annotations

import sys

import click

from .._version import __version__

from .errors import GranchainError
from .names import BACKENDS, EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_OK, PLOT_KINDS


def _stderr_is_terminal() -> bool:
    return sys.stderr.isatty()


#: raised by click >= 8.2 for a group called without arguments (click 8.1 prints the help)
_NO_ARGS_IS_HELP = getattr(click.exceptions, "NoArgsIsHelpError", ())


def _set_without_equals(argv, exc) -> str:
    """The hint for `--set KEY VALUE` (click: "unexpected extra argument"), else ''."""
    if not isinstance(exc, click.UsageError) or "extra argument" not in exc.format_message():
        return ""
    argv = list(sys.argv[1:] if argv is None else argv)
    for i, a in enumerate(argv[:-2]):
        if a == "--set" and "=" not in argv[i + 1] and not argv[i + 2].startswith("-"):
            key, value = argv[i + 1], argv[i + 2]
            return (f"--set takes KEY=VALUE as one word (got '--set {key} {value}'); "
                    f"use --set {key}={value}")
    return ""


class OneLineErrors(click.Group):
    """A click group whose errors are one line on stderr, no usage, no traceback: bad options
    (click's, exit 2) and every GranchainError the API raises, with the exit code it carries
    (the user guide's table).  Anything else is a bug: its traceback, exit 1."""

    def main(self, *args, **kwargs):
        kwargs["standalone_mode"] = False
        try:
            rv = super().main(*args, **kwargs)
        except _NO_ARGS_IS_HELP as exc:  # a bare `granchain` (click >= 8.2): usage, no error
            click.echo(exc.format_message())
            sys.exit(EXIT_OK)
        except click.ClickException as exc:
            hint = _set_without_equals(args[0] if args else kwargs.get("args"), exc)
            click.echo(f"error: {hint or exc.format_message()}", err=True)
            sys.exit(EXIT_BAD_INPUT if isinstance(exc, click.UsageError) else exc.exit_code)
        except GranchainError as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(exc.exit_code)
        except (click.exceptions.Abort, KeyboardInterrupt):
            click.echo("error: interrupted; finished realizations and saved states are kept: "
                       "run the same command again to resume", err=True)
            sys.exit(EXIT_INTERRUPTED)
        sys.exit(rv if isinstance(rv, int) else EXIT_OK)


#: the --point option of run and status
POINT_HELP = ("Only this point of a sweep: its index (index.csv's 'point', from 0), its name "
              "(e.g. amplitude=0.1_dt=0.1) or KEY=VALUE of a swept key (e.g. amplitude=0.1); "
              "repeatable.")


@click.group(cls=OneLineErrors, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="granchain")
def main() -> None:
    """granchain: ensembles of disordered granular chains (Hertz, its FPUT expansions fput3 and
    fput4, or harmonic)."""


@main.command("run")
@click.argument("spec_file", metavar="CONFIG.yaml", type=str)
@click.option("-o", "--output", type=click.Path(), default=None,
              help="netCDF output file, or folder for a sweep (overrides output.path).")
@click.option("-j", "--n-jobs", type=int, default=-1, show_default=True,
              help="Worker processes; -1 uses all cores.")
@click.option("-q", "--quiet", is_flag=True,
              help="No progress bar or summary (warnings are still printed).")
@click.option("--force", is_flag=True,
              help="Overwrite an output or discard a checkpoint made from a different spec.")
@click.option("--strict", is_flag=True,
              help="Fail (exit 3, nothing written) if a realization's energy error exceeds "
                   "integration.energy_tolerance.")
@click.option("--wait", is_flag=True,
              help="Wait for another granchain process on the same output (default: exit 4).")
@click.option("--backend", type=click.Choice(list(BACKENDS)), default=None,
              help="Where realizations run (default: ensemble.backend, loky = local pool).")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Dask scheduler address for --backend dask, e.g. tcp://host:8786.")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="Override a spec key, e.g. --set chain.N=2000 (repeatable).")
@click.option("--join", is_flag=True,
              help="Work on the output together with other processes that --join it (one "
                   "machine or many sharing the file system).")
@click.option("--point", "points", multiple=True, metavar="SELECTOR", help=POINT_HELP)
def run_cmd(spec_file, output, n_jobs, quiet, force, strict, wait, backend, scheduler,
            overrides, join, points):
    """Run the ensemble (or every point of the sweep) of the YAML spec file CONFIG.yaml.

    Finished realizations are checkpointed; after a kill or Ctrl-C the same command resumes,
    and points already complete are skipped.
    """
    from .._numba_cache import cache_is_cold
    from .api import RunFailure, run_plan
    from ..ensemble.sweep import load_plan, parse_overrides

    def warn(line):
        click.echo(f"warning: {line}", err=True)

    plan = load_plan(spec_file, output, parse_overrides(overrides), points)
    if not quiet and _stderr_is_terminal() and cache_is_cold():
        click.echo("compiling kernels (once per install) ...", err=True)
    results = run_plan(plan, n_jobs=n_jobs, progress=not quiet, force=force, strict=strict,
                       wait=wait, backend=backend, scheduler=scheduler, warn=warn,
                       join=join)
    for r in results:  # never silenced by -q (only the progress bar and the summary are)
        for line in r.warning_lines():
            warn(line)
    if not quiet:
        for r in results:
            click.echo(r.summary())
        if plan.is_sweep:
            n, of = len(plan.points), len(plan.all_points)
            click.echo(f"sweep of {of} points in {plan.folder}"
                       + (f" ({n} of them run: --point)" if n != of else "")
                       + f"; index: {plan.index_path}")
        elif results and results[0].status == "written":
            click.echo(f"  variables: {', '.join(results[0].variables)}; open with "
                       f"xarray.open_dataset('{results[0].path}')")
        from .report import stale_analysis

        for r in results:
            stale = stale_analysis(r.path) if r.status == "written" else None
            if stale:
                click.echo(f"stale: {stale}")
    problems = [line for r in results for line in r.problems()]
    if problems:
        for line in problems[:-1]:
            click.echo(f"error: {line}", err=True)
        raise RunFailure(problems[-1])


@main.command("status")
@click.argument("spec_file", metavar="CONFIG.yaml", type=str)
@click.option("-o", "--output", type=click.Path(), default=None,
              help="Output file or sweep folder, if not output.path.")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="The same overrides as given to granchain run.")
@click.option("-j", "--n-jobs", type=int, default=-1, show_default=True,
              help="Workers the estimate assumes; -1: all cores.")
@click.option("--no-calibrate", is_flag=True,
              help="Skip the compute-time estimate (a short timed run of realization 0).")
@click.option("--point", "points", multiple=True, metavar="SELECTOR", help=POINT_HELP)
def status_cmd(spec_file, output, overrides, n_jobs, no_calibrate, points):
    """List each point of CONFIG.yaml (a spec or a sweep) with its realizations done/total,
    the model its scene requires (docs/MODELS.md), and what a run needs: memory, disk and
    (from a short calibration) compute time.

    It takes the YAML spec the outputs are made from, not a run file.
    """
    from ..ensemble.sweep import load_plan, parse_overrides
    from .report import status_lines

    plan = load_plan(spec_file, output, parse_overrides(overrides), points)
    for line, warning in status_lines(plan, n_jobs, calibrate=not no_calibrate):
        click.echo(line, err=warning)


@main.command("merge")
@click.argument("runs", metavar="RUN.nc|CHECKPOINT...", nargs=-1, required=True)
@click.option("-o", "--output", required=True, type=click.Path(), help="The merged run file.")
def merge_cmd(runs, output):
    """Merge runs of the same physics made apart (other machines, ensemble.subset): run files
    or checkpoint folders, disjoint or overlapping (bit-equal) realizations."""
    from ..ensemble.merge import merge

    path, n = merge(runs, output)
    click.echo(f"wrote {path}: {n} realization{'' if n == 1 else 's'} merged from "
               f"{len(runs)} run(s)")


@main.command("compare")
@click.argument("run_a", metavar="A.nc", type=str)
@click.argument("run_b", metavar="B.nc", type=str)
@click.option("--bootstrap", "n_bootstrap", type=click.IntRange(min=1), default=200,
              show_default=True, help="Paired bootstrap resamples for the bands.")
@click.option("--seed", type=int, default=0, show_default=True, help="Bootstrap seed.")
def compare_cmd(run_a, run_b, n_bootstrap, seed):
    """Compare two runs of the same chains pairwise: beta_A - beta_B and <P>*_A - <P>*_B (and
    log10 Lambda where both have it), each realization against its own chain, with paired
    bootstrap bands (docs/ANALYSIS.md).  Two files of different chains (their chain_hash),
    realizations or sample times are refused.
    """
    from ..analysis import AnalysisParams
    from .api import compare_files
    from .report import compare_lines

    c = compare_files(run_a, run_b, AnalysisParams(n_bootstrap=n_bootstrap, seed=seed))
    for line in compare_lines(c):
        click.echo(line)


@main.command("analyze")
@click.argument("runs", metavar="RUN.nc|SWEEP_FOLDER...", nargs=-1, required=True)
@click.option("-o", "--output", type=click.Path(), default=None,
              help="Analysis file (one run) or folder (several); default RUN_analysis.nc.")
@click.option("--smoothing-decades", type=click.FloatRange(min=0, min_open=True), default=0.5,
              show_default=True, help="LOWESS window for beta, in decades of t.")
@click.option("--bootstrap", "n_bootstrap", type=click.IntRange(min=0), default=200,
              show_default=True, help="Bootstrap resamples for the beta band (0: none).")
@click.option("--seed", type=int, default=0, show_default=True, help="Bootstrap seed.")
@click.option("--eta-min", type=click.FloatRange(min=1), default=100.0, show_default=True,
              help="Profile-slope fit eta from |n-n0| >= ETA_MIN (beyond the core) ...")
@click.option("--eta-max-fraction", type=click.FloatRange(min=0, min_open=True), default=0.25,
              show_default=True, help="... to |n-n0| <= fraction * t.")
@click.option("--eta-inner-min", type=click.FloatRange(min=1), default=10.0, show_default=True,
              help="eta_inner: the same fit from |n-n0| >= ETA_INNER_MIN (over the core).")
@click.option("-q", "--quiet", is_flag=True, help="No summary table.")
def analyze_cmd(runs, output, smoothing_decades, n_bootstrap, seed, eta_min, eta_max_fraction,
                eta_inner_min, quiet):
    """Derive beta, <P>, <P>*, <h_n0>, profiles, gap maps and fronts from run files.

    A run still in progress (or interrupted) is analyzed from the realizations in its
    checkpoint.
    """
    from ..analysis import AnalysisError, AnalysisParams
    from .api import AnalysisIncomplete, analyze_files, plural, summary_table

    params = AnalysisParams(smoothing_decades=smoothing_decades, n_bootstrap=n_bootstrap,
                            seed=seed, eta_min=eta_min, eta_max_fraction=eta_max_fraction,
                            eta_inner_min=eta_inner_min)
    failures = []
    try:
        done = analyze_files(runs, output, params)
    except AnalysisIncomplete as exc:  # a sweep folder with foreign or broken files
        done, failures = exc.done, exc.failures
    if quiet:  # the summary's warnings are printed anyway
        from ..analysis import narrow_eta_warnings

        for line in narrow_eta_warnings([a for _, a in done]):
            click.echo(line, err=True)
    if not quiet and done:
        click.echo(summary_table([a for _, a in done]))
        for path, a in done:
            ex = a.attrs.get("realizations_excluded", "none")
            part = (f" of {a.attrs.get('realizations_total')}, a partial ensemble from the "
                    f"checkpoint" if int(a.attrs.get("partial", 0)) else "")
            used = plural(int(a.attrs["realizations_used"]), "realization")
            click.echo(f"wrote {path} (from {used}{part}"
                       + (f"; excluded as blown up: {ex}" if ex != "none" else "") + ")")
    for line in failures[:-1]:
        click.echo(f"error: {line}", err=True)
    if failures:
        raise AnalysisError(f"{failures[-1]} (left out; {plural(len(done), 'other run file')} "
                            f"analyzed)")


@main.command("modes")
@click.argument("spec_file", metavar="CONFIG.yaml", type=str)
@click.option("-o", "--output", type=click.Path(), default=None,
              help="Modes file (default: beside output.path, with a _modes.nc suffix).")
@click.option("-j", "--n-jobs", type=int, default=-1, show_default=True,
              help="Worker processes; -1 uses all cores.")
@click.option("-q", "--quiet", is_flag=True, help="No progress bar or summary.")
@click.option("--shapes", is_flag=True, help="Keep every eigenvector too (N^2 numbers each).")
@click.option("--force", is_flag=True, help="Overwrite a modes file of other chains.")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="Override a spec key, e.g. --set chain.N=2000 (repeatable).")
def modes_cmd(spec_file, output, n_jobs, quiet, shapes, force, overrides):
    """Normal modes of every realization of CONFIG.yaml (the linearized chain, F > 0):
    frequencies, participation numbers, centres and localization lengths, then their
    analysis (density of states, <P_k> and <l_k> against frequency; docs/MODES.md)."""
    from ..ensemble.modes_pipeline import modes_of
    from ..ensemble.sweep import load_plan, parse_overrides

    plan = load_plan(spec_file, None, parse_overrides(overrides))
    if plan.is_sweep:
        raise click.UsageError("granchain modes takes one spec, not a sweep")
    r = modes_of(plan.points[0].spec, output, n_jobs=n_jobs, progress=not quiet, force=force,
                 shapes=shapes, warn=lambda line: click.echo(f"warning: {line}", err=True))
    if not quiet:
        click.echo(r.summary())


@main.command("plot")
@click.argument("analyses", metavar="ANALYSIS.nc|SWEEP_FOLDER...", nargs=-1, required=True)
@click.option("-k", "--kind", required=True,
              type=click.Choice(list(PLOT_KINDS)),
              help="Figure kind.")
@click.option("-o", "--output", required=True, type=click.Path(),
              help="Figure file, .png or .pdf.")
@click.option("--dpi", type=float, default=None,
              help="Dots per inch (default 300; in a PDF, of the colour maps).")
@click.option("--size", default=None, metavar="WxH",
              help="Figure size in inches, e.g. 6.4x4.8 (default: the kind's own).")
def plot_cmd(analyses, kind, output, dpi, size):
    """Draw one figure of the paper's kinds from analysis files (or the analysis files of
    an analyzed sweep folder)."""
    from .api import plot_files

    path = plot_files(analyses, kind, output, dpi=dpi, size=size)
    click.echo(f"wrote {path}")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
