"""What every figure shares: the print style and its limits (dpi, size, fonts), the one-line
PlotError, the check that an analysis holds what a kind needs, a time series against log10 t
with its band, and a colour-map panel."""

from __future__ import annotations


import numpy as np
import xarray as xr

from ..interface.errors import GranchainError
from ..interface.names import EXIT_BAD_INPUT

#: dots per inch of a written figure unless told otherwise (print resolution; for a PDF it is
#: the resolution of the rasterized colour maps, the rest stays vector)
DEFAULT_DPI = 300
#: the dpi a figure may be written at
DPI_RANGE = (20.0, 2400.0)
#: the width and height a figure may have, inches
SIZE_RANGE = (1.0, 50.0)
#: the most pixels along either side of a raster figure (matplotlib's Agg limit is 2^16)
MAX_PIXELS = 2 ** 16 - 1
#: the smallest text (tick labels, legends, titles, labels) at a kind's own size, points
MIN_FONT_PT = 9.0
_STYLE = {"font.size": 10.0, "axes.titlesize": 10.0, "axes.labelsize": 10.0,
          "xtick.labelsize": MIN_FONT_PT, "ytick.labelsize": MIN_FONT_PT,
          "legend.fontsize": MIN_FONT_PT, "legend.title_fontsize": MIN_FONT_PT,
          "figure.titlesize": 10.0}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


class PlotError(GranchainError, ValueError):
    """An analysis file lacks what a plot kind needs, or a bad size or dpi; one line."""

    exit_code = EXIT_BAD_INPUT


def parse_size(size) -> tuple[float, float]:
    """(width, height) in inches from "WIDTHxHEIGHT" (e.g. "6.4x4.8") or a pair of numbers;
    PlotError unless both are numbers within SIZE_RANGE."""
    lo, hi = SIZE_RANGE
    allowed = (f"give WIDTHxHEIGHT in inches, two numbers from {lo:g} to {hi:g}, "
               f"e.g. 6.4x4.8")
    try:
        if isinstance(size, str):
            parts = size.strip().lower().split("x")
            if len(parts) != 2:
                raise ValueError
            w, h = (float(x) for x in parts)
        else:
            w, h = (float(x) for x in size)
    except (TypeError, ValueError):
        raise PlotError(f"size {size!r} is not WIDTHxHEIGHT: {allowed}") from None
    if not (lo <= w <= hi and lo <= h <= hi):
        raise PlotError(f"size {size!r} is out of range: {allowed}")
    return w, h


def check_dpi(dpi) -> float:
    """The dpi to write at: DEFAULT_DPI for None; PlotError unless a number in DPI_RANGE."""
    if dpi is None:
        return float(DEFAULT_DPI)
    lo, hi = DPI_RANGE
    ok = isinstance(dpi, (int, float)) and not isinstance(dpi, bool) and lo <= dpi <= hi
    if not ok:
        raise PlotError(f"dpi {dpi!r}: give a number from {lo:g} to {hi:g} "
                        f"(default {DEFAULT_DPI})")
    return float(dpi)


#: a log axis whose view lies within this range labels its ticks as plain numbers (0.01, 1,
#: 300); beyond it, decades as powers of ten
PLAIN_LOG_RANGE = (1e-3, 1e4)


def _plain_number(x: float) -> str:
    return f"{x:.6g}"


def plain_log_formatter(minor: bool = False):
    """The tick formatter of a log axis: matplotlib's choice of which ticks to label (decades;
    within about a decade also 2, 3, 5, ...), each label a plain number ("6", not "6×10⁰")
    where the whole view lies within PLAIN_LOG_RANGE, or is not a decade; decades beyond the
    range as powers of ten."""
    from matplotlib.ticker import LogFormatterSciNotation

    class PlainLogFormatter(LogFormatterSciNotation):
        def __call__(self, x, pos=None):
            text = super().__call__(x, pos)
            if not text or x <= 0:
                return text
            lo, hi = sorted(abs(v) for v in self.axis.get_view_interval())
            decade = abs(np.log10(x) - round(np.log10(x))) < 1e-9
            if (PLAIN_LOG_RANGE[0] <= lo and hi <= PLAIN_LOG_RANGE[1]) or not decade:
                return _plain_number(x)
            return text

    return PlainLogFormatter(10.0, labelOnlyBase=not minor)


def plain_log_ticks(fig) -> None:
    """Every log axis of the figure labelled by plain_log_formatter (major and minor ticks)."""
    for ax in fig.axes:
        for axis, scale in ((ax.xaxis, ax.get_xscale()), (ax.yaxis, ax.get_yscale())):
            if scale == "log":
                axis.set_major_formatter(plain_log_formatter())
                axis.set_minor_formatter(plain_log_formatter(minor=True))


def _label(a: xr.Dataset) -> str:
    return a.attrs.get("label", a.attrs.get("source_run", "run"))


def _need(analyses, var, kind, hint):
    have = [a for a in analyses if var in a]
    if not have:
        raise PlotError(f"plot kind '{kind}' needs '{var}' in the analysis file ({hint})")
    return have


def _band_patch(text, color="0.45"):
    from matplotlib.patches import Patch

    return Patch(facecolor=color, alpha=0.3, lw=0, label=text)


#: a legend of up to this many entries goes where it covers the fewest data (matplotlib's
#: "best"); a longer one goes beside the axes, off the data
RUN_LEGEND_INSIDE = 3
#: the width of a legend character at the print style's legend font, inches (about)
LEGEND_INCH_PER_CHAR = 0.068


def run_legend(ax, handles):
    """The legend of the lines of ``ax``: inside when short (RUN_LEGEND_INSIDE), else beside
    the axes at their upper right, where it covers nothing."""
    if len(handles) <= RUN_LEGEND_INSIDE:
        return ax.legend(handles=handles)
    fig = ax.figure
    if not getattr(fig, "_legend_room", False):  # widen the figure by the legend's width once
        chars = max(len(h.get_label()) for h in handles)
        w, h = fig.get_size_inches()
        fig.set_size_inches(w + 0.5 + LEGEND_INCH_PER_CHAR * chars, h)
        fig._legend_room = True
    return ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                     borderaxespad=0.0)


#: a reference line's meaning longer than this many characters puts the legend below the axes
#: in one column (two side by side would run off a figure of a kind's own width)
REF_LEGEND_COLUMN_CHARS = 48


def _timeseries(analyses, x, y, lo=None, hi=None, ylabel="", logy=False, refs=(),
                band="", figsize=(6, 4.2), vrefs=()):
    """One line per analysis of y against log10 x, with an optional band lo..hi (``band``
    says what it is, in the legend), horizontal reference lines ``refs``: (y, line style,
    meaning) and vertical ones ``vrefs``: (log10 x, line style, meaning; the meaning listed
    once however many lines share it), listed in a legend below the axes."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    labels = [_label(a) for a in analyses]
    if len(set(labels)) < len(labels):  # the same parameters: tell the runs apart
        labels = [f"{lab}, t≤{float(a['time'].values[-1]):g}, "
                  f"R={a.attrs.get('realizations_used', '?')}" for lab, a in zip(labels, analyses)]
    banded = []
    for a, lab in zip(analyses, labels):
        lx = np.log10(a[x].values)
        (line,) = ax.plot(lx, a[y].values, label=lab)
        if lo is not None and lo(a) is not None:
            ax.fill_between(lx, lo(a), hi(a), color=line.get_color(), alpha=0.25, lw=0)
            banded.append(line.get_color())
    handles = ax.get_legend_handles_labels()[0]
    if banded and band:
        handles.append(_band_patch(band, banded[0] if len(analyses) == 1 else "0.45"))
    ref_lines = [ax.axhline(r, ls=ls, lw=0.9, color="0.35", label=text) for r, ls, text in refs]
    said = set()
    for r, ls, text in vrefs:
        line = ax.axvline(r, ls=ls, lw=0.9, color="0.5", label=text)
        if text not in said:
            ref_lines.append(line)
            said.add(text)
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(r"$\log_{10} t$")
    ax.set_ylabel(ylabel)
    run_legend(ax, handles)
    if ref_lines:  # two columns where the meanings are short enough to fit side by side
        wide = max(len(line.get_label()) for line in ref_lines) > REF_LEGEND_COLUMN_CHARS
        fig.legend(handles=ref_lines, loc="outside lower center", ncols=1 if wide else 2)
    return fig, ax



def _map_panel(fig, ax, x, y, z, title, cbar, cax=None, per_realization=False, ylabel="t"):
    """A colour map z(y, x) in ax, its colorbar (in cax, or beside ax), its y axis cut to the
    data's times (nearest shading would add half a cell beyond the first and last)."""
    finite = z[np.isfinite(z)]
    vmin = max(finite.min(), finite.max() - 12) if finite.size else None
    im = ax.pcolormesh(x, y, z, shading="nearest", cmap="viridis", rasterized=True,
                       vmin=vmin if per_realization else 0.0,
                       vmax=None if per_realization else 1.0)
    if cax is not None:
        fig.colorbar(im, cax=cax, label=cbar)
    else:
        fig.colorbar(im, ax=ax, label=cbar)
    if y.size > 1:
        ax.set_ylim(y.min(), y.max())
    ax.set_title(title)
    ax.set_ylabel(ylabel)
    return im


def _panels(analyses, var: str, kind: str, hint: str, height: float, width: float = 6.5):
    """One panel a run for the analyses that hold ``var`` (PlotError, naming ``hint``, if none
    does): (figure, [(axes, analysis), ...]), stacked, ``height`` inches each."""
    have = _need(analyses, var, kind, hint)
    fig, axes = _plt().subplots(len(have), 1, figsize=(width, height * len(have)),
                                squeeze=False, layout="constrained")
    return fig, list(zip(axes[:, 0], have))
