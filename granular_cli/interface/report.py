"""What ``granchain status`` says of a spec or sweep, as lines (the CLI prints them): each
point's realizations done/total, the model its scene requires (estimates/advice.py), the walls
forecast, and for the pending point(s) the memory, disk and compute estimate.  A line is
(text, warning?): a warning goes to stderr."""

from __future__ import annotations

from typing import Iterator, Optional

Line = tuple[str, bool]


def status_report(plan, n_jobs: int = -1, calibrate: bool = True) -> list[Line]:
    """The lines of ``granchain status`` for a sweep.Plan; ``calibrate``: the compute-time
    estimate (a short timed run of realization 0), else none."""
    return list(status_lines(plan, n_jobs, calibrate))


def status_lines(plan, n_jobs: int = -1, calibrate: bool = True) -> Iterator[Line]:
    """status_report's lines as they are found (the CLI prints each at once: the calibration
    takes seconds, and a first run compiles the kernels)."""
    from ..ensemble.pipeline import status

    rows = status(plan)
    width = max(len(str(r[2])) for r in rows)
    for name, params, path, st, done, total in rows:
        yield f"{str(path):{width}s}  {done:6d}/{total:<6d} {st}", False
    n_done = sum(1 for r in rows if r[3] == "complete")
    yield f"{n_done} of {len(rows)} point(s) complete", False
    for name, params, path, st, done, total in rows:
        stale = stale_analysis(path) if st == "complete" else None
        if stale:
            yield f"stale: {stale}", False
    yield from _model_advice(plan)
    pending = [pt for pt, r in zip(plan.points, rows) if r[3] != "complete"]
    yield from _walls(pending)
    timings: dict = {}  # one timed run per law and method, shared by the lines below
    for pt in pending[:1] if plan.is_sweep else pending:
        yield from _estimate(pt, plan.is_sweep, n_jobs, calibrate, timings)
    if plan.is_sweep and len(pending) > 1:
        yield from _sweep_estimate(pending, n_jobs, calibrate, timings)


def _model_advice(plan) -> list[Line]:
    """What each law of the plan is (its one-line summary), then the model the scene requires
    (advice.py, docs/MODELS.md): one or two lines for a spec;
    for a sweep, those of each point, its name first (a line without advice once); a model
    cheaper than the advice is a warning."""
    from ..estimates.advice import advice_lines

    out: list[Line] = [(f"law: {law.name}: {law.summary}", False)  # what each law is
                       for law in dict.fromkeys(pt.spec.law for pt in plan.points)]
    said = set()
    for pt in plan.points:
        lines, warnings = advice_lines(pt.spec)
        if lines[0].startswith("model: no measured"):
            if lines[0] not in said:
                out.append((lines[0], False))
            said.add(lines[0])
            continue
        name = f"{pt.name}: " if plan.is_sweep else ""
        out.append((f"{name}{lines[0]}", False))
        out += [(line, False) for line in lines[1:]]
        out += [(f"warning: {name}{w}", True) for w in warnings]
    return out


def _walls(pending) -> list[Line]:
    """Before the estimate (it is the first thing to fix): a pending point whose energy will
    reach a wall."""
    from ..estimates.forecast import wall_forecast

    out: list[Line] = []
    for pt in pending:
        f = wall_forecast(pt.spec)
        if f is not None and f.warns:
            out.append((f"warning: {pt.path}: {f.line()}", True))
    return out


def _timed(spec, jobs: int, timings: dict):
    """calibration.calibrate of ``spec``: its Calibration.  The measurement is kept in
    ``timings`` and reused for another point that differs from it only in its amplitude, seed
    or count (the steps' rate, the observers' cost per realization and the kernels' load do
    not depend on them; they do on the law, method, dt, N, t_max and the observables)."""
    import json

    from ..estimates.calibration import measure, predict

    if spec.integration.dt == "auto":  # its pilots choose dt on the capped chain: each its own
        t, resolved = measure(spec, jobs)
        return predict(resolved, t, jobs)
    d = spec._identity()
    d["excitation"].pop("amplitude", None)
    for k in ("seed", "realizations", "subset"):
        d["ensemble"].pop(k, None)
    key = json.dumps(d, sort_keys=True)
    if key not in timings:
        timings[key] = measure(spec, jobs)[0]
    return predict(spec, timings[key], jobs)


def _estimate(pt, is_sweep: bool, n_jobs: int, calibrate: bool,
              timings: dict) -> Iterator[Line]:
    from ..ensemble.backends import resolve_n_jobs
    from ..estimates.forecast import no_forecast_reason
    from ..estimates.resources import estimate

    jobs = resolve_n_jobs(n_jobs, pt.spec.ensemble.realizations)
    label = f" (first pending point, {pt.name})" if is_sweep else ""
    yield f"estimate{label}:", False
    for line in estimate(pt.spec, jobs).lines():
        yield f"  {line}", False
    no_forecast = no_forecast_reason(pt.spec)
    if no_forecast:
        yield (f"  walls: not forecast ({no_forecast}); wall_time in the run file tells "
               f"afterwards", False)
    if calibrate:
        try:
            yield f"  {_timed(pt.spec, jobs, timings).line(jobs)}", False
        except ValueError as exc:  # dt: auto found no dt
            yield f"  compute: unknown ({exc})", False


def _sweep_estimate(pending, n_jobs: int, calibrate: bool, timings: dict) -> Iterator[Line]:
    """Each pending point of a sweep in one line (its largest memory, its disk, its compute
    time) and their total, the points run one after another.  The compute times come from the
    cost model (calibration.predict) of one timed run per point that differs in more than its
    amplitude, seed or count (a sweep over amplitudes: one; see _timed)."""
    from ..ensemble.backends import resolve_n_jobs
    from ..estimates.calibration import _fmt_time
    from ..estimates.resources import _human, estimate

    yield ("estimate of each pending point (compute: the cost model of one timed run per "
           "point but its amplitude):" if calibrate else "estimate of each pending point:"), False
    disk, seconds = 0, 0.0
    for pt in pending:
        jobs = resolve_n_jobs(n_jobs, pt.spec.ensemble.realizations)
        e = estimate(pt.spec, jobs)
        disk += e.parts_bytes + e.output_bytes
        line = (f"  {pt.name}: memory {_human(e.run_memory)}, disk "
                f"{_human(e.parts_bytes + e.output_bytes)}")
        if calibrate:
            try:
                c = _timed(pt.spec, jobs, timings)
                seconds += c.seconds
                line += f", compute about {_fmt_time(c.seconds)}"
            except ValueError as exc:  # dt: auto found no dt
                line += f", compute unknown ({exc})"
        yield line, False
    total = f"  total ({len(pending)} points, one after another): disk {_human(disk)}"
    if calibrate:
        total += f", compute about {_fmt_time(seconds)}"
    yield total, False


def stale_analysis(run_path) -> Optional[str]:
    """One line where the analysis file beside a run file (RUN_analysis.nc) was made from
    fewer (or other) realizations of the same run than the run file now holds (an ensemble
    that grew): "analyze again"; None where there is none, or it is up to date."""
    from pathlib import Path

    from .api import default_analysis_path

    run_path = Path(run_path)
    analysis = default_analysis_path(run_path)
    if not (analysis.is_file() and run_path.is_file()):
        return None
    try:
        import netCDF4

        with netCDF4.Dataset(run_path) as r, netCDF4.Dataset(analysis) as a:
            same_run = a.getncattr("realization_hash") == r.getncattr("realization_hash")
            used, now = int(a.getncattr("realizations_total")), r.dimensions["realization"].size
    except (OSError, AttributeError, KeyError, ValueError):  # not ours, or unreadable: silent
        return None
    if not same_run or used == now:
        return None
    return (f"{analysis} is of {used} realization(s), {run_path} now holds {now}: analyze "
            f"again (granchain analyze {run_path})")


def compare_lines(c: dict) -> list[str]:
    """What ``granchain compare A B`` prints of api.compare_files' result: the realizations
    paired, beta_a - beta_b at t_max and at t_c with their 95% paired bands, <P>* of both and
    their difference (also relative to B's), and log10 Lambda(t_max) where both have it."""
    a, b = c["names"]
    f = lambda x, ci, fmt="+.3f": f"{x:{fmt}} [{ci[0]:{fmt}}, {ci[1]:{fmt}}]"  # noqa: E731
    ref = c["pstar_b"]
    pct = [100 * x / ref for x in (c["pstar_diff"], *c["pstar_diff_ci"])]
    lines = [f"{a} - {b}: {c['realizations']} realization(s) paired (each against its own "
             f"chain; bands: 95% paired bootstrap)",
             f"  beta at t_max = {c['t_last']:.4g}: {f(c['diff_last'], c['diff_last_ci'])} "
             f"(one-sided fits)",
             f"  beta at t_c = {c['t_centered']:.4g}: "
             f"{f(c['diff_centered'], c['diff_centered_ci'])} (where the centred fits last apply)",
             f"  <P>*: {c['pstar_a']:.4g} ({a}), {ref:.4g} ({b}); difference "
             f"{f(c['pstar_diff'], c['pstar_diff_ci'], '+.4g')}, "
             f"{pct[0]:+.1f}% [{pct[1]:+.1f}%, {pct[2]:+.1f}%] of {b}'s"]
    if "log10_lyapunov_diff" in c:
        lines.append(f"  log10 Lambda(t_max): {c['log10_lyapunov_a']:.3f} ({a}), "
                     f"{c['log10_lyapunov_b']:.3f} ({b}); difference "
                     f"{f(c['log10_lyapunov_diff'], c['log10_lyapunov_diff_ci'])}")
    return lines
