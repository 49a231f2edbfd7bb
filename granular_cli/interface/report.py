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
