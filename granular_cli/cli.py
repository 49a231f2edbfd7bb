"""The granchain command line: parse, validate, call the Python API (granular_cli.api)."""

from __future__ import annotations

import sys

import click

from ._version import __version__

#: exit codes (documented in the README)
EXIT_BAD_INPUT = 2
EXIT_RUN_FAILED = 3


class BadInput(click.ClickException):
    exit_code = EXIT_BAD_INPUT


class Failed(click.ClickException):
    exit_code = EXIT_RUN_FAILED


class OneLineErrors(click.Group):
    """A click group whose errors (bad options included) are one line on stderr, no usage."""

    def main(self, *args, **kwargs):
        kwargs["standalone_mode"] = False
        try:
            rv = super().main(*args, **kwargs)
        except click.ClickException as exc:
            click.echo(f"error: {exc.format_message()}", err=True)
            sys.exit(EXIT_BAD_INPUT if isinstance(exc, click.UsageError) else exc.exit_code)
        except click.exceptions.Abort:
            click.echo("error: aborted", err=True)
            sys.exit(130)
        sys.exit(rv if isinstance(rv, int) else 0)


@click.group(cls=OneLineErrors, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="granchain")
def main() -> None:
    """granchain: ensembles of disordered granular chains (Hertz or harmonic)."""


@main.command("run")
@click.argument("spec_file", metavar="SPEC", type=str)
@click.option("-o", "--output", type=click.Path(), default=None,
              help="netCDF output file (overrides output.path of the spec).")
@click.option("-j", "--n-jobs", type=int, default=-1, show_default=True,
              help="Worker processes; -1 uses all cores.")
@click.option("-q", "--quiet", is_flag=True, help="No progress bar or summary.")
@click.option("--force", is_flag=True,
              help="Overwrite an existing output made from a different spec.")
@click.option("--strict", is_flag=True,
              help="Fail (exit 3, nothing written) if a realization's energy error exceeds "
                   "integration.energy_tolerance.")
def run_cmd(spec_file: str, output: str | None, n_jobs: int, quiet: bool, force: bool,
            strict: bool) -> None:
    """Run the ensemble described by the YAML file SPEC and write a netCDF file."""
    from .api import RunFailure, run
    from .spec import SpecError, load_spec

    try:
        spec = load_spec(spec_file)
        result = run(spec, output=output, n_jobs=n_jobs, progress=not quiet, force=force,
                     strict=strict)
    except SpecError as exc:
        raise BadInput(str(exc)) from None
    except RunFailure as exc:
        raise Failed(str(exc)) from None
    if not quiet:
        click.echo(result.summary())
        if result.status == "written":
            click.echo(f"  variables: m2, participation, center_energy, energy, energy_error, "
                       f"radii (+ requested extras); open with xarray.open_dataset('{result.path}')")


@main.command("analyze")
@click.argument("runs", metavar="RUN.nc...", nargs=-1, required=True)
@click.option("-o", "--output", type=click.Path(), default=None,
              help="Analysis file (one run) or folder (several); default RUN_analysis.nc.")
@click.option("--smoothing-decades", type=click.FloatRange(min=0, min_open=True), default=0.5,
              show_default=True, help="LOWESS window for beta, in decades of t.")
@click.option("--bootstrap", "n_bootstrap", type=click.IntRange(min=0), default=200,
              show_default=True, help="Bootstrap resamples for the beta band (0: none).")
@click.option("--seed", type=int, default=0, show_default=True, help="Bootstrap seed.")
@click.option("--eta-min", type=click.FloatRange(min=1), default=10.0, show_default=True,
              help="Profile-slope fit from |n-n0| >= ETA_MIN ...")
@click.option("--eta-max-fraction", type=click.FloatRange(min=0, min_open=True), default=0.25,
              show_default=True, help="... to |n-n0| <= fraction * t.")
@click.option("-q", "--quiet", is_flag=True, help="No summary table.")
def analyze_cmd(runs, output, smoothing_decades, n_bootstrap, seed, eta_min, eta_max_fraction,
                quiet):
    """Derive beta, <P>, <P>*, <h_n0>, profiles, gap maps and fronts from run files."""
    from .analysis import AnalysisError, AnalysisParams
    from .api import analyze_files, summary_table

    params = AnalysisParams(smoothing_decades=smoothing_decades, n_bootstrap=n_bootstrap,
                            seed=seed, eta_min=eta_min, eta_max_fraction=eta_max_fraction)
    try:
        done = analyze_files(runs, output, params)
    except AnalysisError as exc:
        raise BadInput(str(exc)) from None
    if not quiet:
        click.echo(summary_table([a for _, a in done]))
        for path, a in done:
            click.echo(f"wrote {path} (from {a.attrs['realizations_used']} realizations)")


@main.command("plot")
@click.argument("analyses", metavar="ANALYSIS.nc...", nargs=-1, required=True)
@click.option("-k", "--kind", required=True,
              type=click.Choice(["m2", "beta", "participation", "pstar", "center", "profile",
                                 "gaps", "spacetime", "velocity"]),
              help="Figure kind.")
@click.option("-o", "--output", required=True, type=click.Path(),
              help="Figure file, .png or .pdf.")
def plot_cmd(analyses, kind, output):
    """Draw one figure of the paper's kinds from analysis files."""
    from .analysis import AnalysisError
    from .api import plot_files
    from .plots import PlotError

    try:
        path = plot_files(analyses, kind, output)
    except (AnalysisError, PlotError) as exc:
        raise BadInput(str(exc)) from None
    click.echo(f"wrote {path}")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
