"""Figures of the paper's kinds (docs/MODEL.md §6) from analysis Datasets; matplotlib, headless
(Agg).

One function per kind; each takes a list of analysis Datasets (several runs in one figure are
told apart by their parameters in the legend) and returns a matplotlib Figure.  Figures use
matplotlib's constrained layout, so that tick labels, axis labels (log axes included), titles,
colorbars and legends fit; ``plot`` writes them at print resolution (DEFAULT_DPI) with text of
at least MIN_FONT_PT points at each kind's own size.  Positions along the chain are measured
from the excited bead n0 (``n - n0``).
"""


from __future__ import annotations

import functools
from pathlib import Path
from typing import Callable, Optional, Sequence, Union

import xarray as xr

from ..interface.names import PLOT_KINDS
from .base import (DEFAULT_DPI, DPI_RANGE, MAX_PIXELS, MIN_FONT_PT, SIZE_RANGE,  # noqa: F401
                   PlotError, _plt, _STYLE, check_dpi, parse_size,
                   plain_log_ticks)
from .chaos import plot_dvd, plot_gali, plot_lyapunov
from .maps import plot_gaps, plot_profile, plot_spacetime, plot_velocity
from .modes import plot_equipartition, plot_mode_energy, plot_spectrum
from .spreading import (plot_amplitude, plot_beta, plot_center, plot_m2,  # noqa: F401
                        plot_participation, plot_pstar, plot_transmission, pstar_groups)


_KINDS: dict[str, Callable] = {
    "m2": plot_m2,
    "beta": plot_beta,
    "participation": plot_participation,
    "pstar": plot_pstar,
    "amplitude": plot_amplitude,
    "center": plot_center,
    "profile": plot_profile,
    "gaps": plot_gaps,
    "spacetime": plot_spacetime,
    "velocity": plot_velocity,
    "lyapunov": plot_lyapunov,
    "dvd": plot_dvd,
    "spectrum": plot_spectrum,
    "equipartition": plot_equipartition,
    "mode_energy": plot_mode_energy,
    "transmission": plot_transmission,
    "gali": plot_gali,
}


#: the variable every analysis drawn by these kinds must hold (each draws every file's own
#: series); the other kinds say what they need themselves (base._need)
NEEDS_EVERY = {"m2": "log10_m2_mean", "beta": "beta", "participation": "participation_mean",
               "pstar": "participation_star", "center": "center_energy_mean"}


def _check_every(analyses, kind: str) -> None:
    """PlotError (one line) naming the first analysis that lacks what ``kind`` draws."""
    var = NEEDS_EVERY.get(kind)
    for a in analyses if var is not None else ():
        if var not in a:
            name = a.encoding.get("source") or a.attrs.get("label", "an analysis")
            what = ("a modes analysis: plot kind spectrum draws it" if "density_of_states_mean"
                    in a else "not the analysis of a run: granchain analyze RUN.nc makes one")
            raise PlotError(f"plot kind '{kind}' needs '{var}' in every analysis file; "
                            f"'{name}' has none ({what})")


def _styled(kind: Callable) -> Callable:
    """A kind drawn with the print style (_STYLE: text of at least MIN_FONT_PT points) and
    plain tick labels on its log axes (base.plain_log_ticks)."""
    @functools.wraps(kind)
    def draw(analyses):
        with _plt().rc_context(_STYLE):
            fig = kind(analyses)
            plain_log_ticks(fig)
            return fig
    return draw


KINDS: dict[str, Callable] = {k: _styled(_KINDS[k]) for k in PLOT_KINDS}  # names.py: once


def plot(analyses: Sequence[xr.Dataset], kind: str, output: Union[str, Path], *,
         dpi: Optional[float] = None,
         size: Union[str, Sequence[float], None] = None) -> Path:
    """Draw figure ``kind`` of the analyses into ``output`` (.png or .pdf), ``size`` inches
    ("WIDTHxHEIGHT" or (width, height); default: the kind's own) at ``dpi`` dots per inch
    (default DEFAULT_DPI): a PNG of size x dpi pixels."""
    if kind not in KINDS:
        raise PlotError(f"unknown plot kind '{kind}' (allowed: {', '.join(KINDS)})")
    out = Path(output)
    if out.suffix.lower() not in (".png", ".pdf"):
        raise PlotError(f"output '{out}' must end in .png or .pdf")
    dpi = check_dpi(dpi)
    inches = parse_size(size) if size is not None else None
    _check_every(analyses, kind)
    plt = _plt()
    fig = KINDS[kind](list(analyses))
    try:
        if inches is not None:
            fig.set_size_inches(inches)
        w, h = fig.get_size_inches()
        if max(w, h) * dpi > MAX_PIXELS:
            raise PlotError(f"a {w:g}x{h:g} inch figure at {dpi:g} dpi is "
                            f"{round(w * dpi)}x{round(h * dpi)} pixels: at most {MAX_PIXELS} "
                            f"a side; give a smaller size or dpi")
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=dpi)
    finally:
        plt.close(fig)
    return out
