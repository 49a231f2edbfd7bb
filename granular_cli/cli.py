"""The granchain command line: parse, validate, call the Python API (granular_cli.api)."""

from __future__ import annotations

import sys

import click

from ._version import __version__

#: exit codes (documented in the README)
EXIT_BAD_INPUT = 2


class BadInput(click.ClickException):
    exit_code = EXIT_BAD_INPUT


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
def run_cmd(spec_file: str, output: str | None, n_jobs: int, quiet: bool, force: bool) -> None:
    """Run the ensemble described by the YAML file SPEC and write a netCDF file."""
    from .api import run
    from .spec import SpecError, load_spec

    try:
        spec = load_spec(spec_file)
        result = run(spec, output=output, n_jobs=n_jobs, progress=not quiet, force=force)
    except SpecError as exc:
        raise BadInput(str(exc)) from None
    if not quiet:
        click.echo(result.summary())
        if result.status == "written":
            click.echo(f"  variables: m2, participation, center_energy, energy, energy_error, "
                       f"radii (+ requested extras); open with xarray.open_dataset('{result.path}')")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
