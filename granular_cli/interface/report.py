"""What ``granchain status`` says of a spec or sweep, as lines (the CLI prints them): each
point's realizations done/total, the model its scene requires (estimates/advice.py), the walls
forecast, and for the pending point(s) the memory, disk and compute estimate.  A line is
(text, warning?): a warning goes to stderr."""

from __future__ import annotations

from typing import Iterator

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
    yield from _model_advice(plan)
    pending = [pt for pt, r in zip(plan.points, rows) if r[3] != "complete"]
    yield from _walls(pending)
    for pt in pending[:1] if plan.is_sweep else pending:
        yield from _estimate(pt, plan.is_sweep, n_jobs, calibrate)


def _model_advice(plan) -> list[Line]:
    """The model the scene requires (advice.py, docs/MODELS.md): one or two lines for a spec;
    for a sweep, those of each point, its name first (a line without advice once); a model
    cheaper than the advice is a warning."""
    from ..estimates.advice import advice_lines

    out: list[Line] = []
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


def _estimate(pt, is_sweep: bool, n_jobs: int, calibrate: bool) -> Iterator[Line]:
    from ..ensemble.backends import resolve_n_jobs
    from ..estimates.calibration import calibrate as timed_run
    from ..estimates.forecast import wall_forecast
    from ..estimates.resources import estimate

    jobs = resolve_n_jobs(n_jobs, pt.spec.ensemble.realizations)
    label = f" (first pending point, {pt.name})" if is_sweep else ""
    yield f"estimate{label}:", False
    for line in estimate(pt.spec, jobs).lines():
        yield f"  {line}", False
    if wall_forecast(pt.spec) is None:
        yield ("  walls: not forecast (F = 0, no long-wave sound speed to bound the front); "
               "wall_time in the run file tells afterwards", False)
    if calibrate:
        try:
            yield f"  {timed_run(pt.spec, jobs).line(jobs)}", False
        except ValueError as exc:  # dt: auto found no dt
            yield f"  compute: unknown ({exc})", False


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
