"""The one realization executor: run, ``run --join`` and ``granchain modes`` compute their
realizations through ``execute`` — each result saved as a checkpoint part as it arrives, the
progress bar moved, a claim released (--join), SIGINT / SIGTERM turned into a stop request
that the workers see (the checkpoint's stop file: they save their states and return), and an
energy tolerance failure turned into a RunFailure.  What a realization is (a run's
run_realization with its retries at dt / 2, a modes realization's spectrum) is the caller's
``iterate``; where it runs (in process, the joblib pool, Dask) is backends.py's."""

from __future__ import annotations

from typing import Callable, Iterator, Optional

from .checkpoint import Checkpoint, StopOnSignals
from .outcome import RunFailure

#: todo -> (i, part or None) for each realization of todo, in any order; None: it stopped
#: (a stop request) before it finished
Iterate = Callable[[list], Iterator[tuple]]


def execute(iterate: Iterate, todo: list, ckpt: Checkpoint, *, bar=None, claims=None,
            stop_name: str = Checkpoint.STOP) -> tuple[list[int], Optional[str]]:
    """Compute the realizations ``todo`` by ``iterate``, saving each part in ``ckpt`` as it
    arrives.  Returns (the realizations saved, in order; the signal's name if a stop was
    requested, else None).  ``claims``: each realization's claim is released when its result
    arrives, and every claim of ``todo`` at the end, whatever happened."""
    from .realization import EnergyToleranceError

    saved: list[int] = []
    if not todo:
        return saved, None
    with StopOnSignals(on_stop=lambda: ckpt.request_stop(stop_name)) as stop:
        gen = iterate(todo)
        try:
            for i, res in gen:  # after a stop request the rest return (i, None) at once
                if res is not None:
                    ckpt.save(i, res)
                    saved.append(i)
                    if bar is not None:
                        bar.update(1)
                if claims is not None:
                    claims.release(i)
        except EnergyToleranceError as exc:
            raise RunFailure(str(exc)) from None
        except OSError:
            raise
        except Exception:
            if not stop.requested:  # a worker hit by the same signal: treat as the stop
                raise
        finally:
            gen.close()
            if claims is not None:
                for i in todo:
                    claims.release(i)
            if stop.requested:
                ckpt.clear_stop(stop_name)
    return saved, stop.requested

