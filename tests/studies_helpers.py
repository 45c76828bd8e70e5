"""Evaluation strategies for the study tests; importable by Dask workers (module level)."""

from __future__ import annotations

import os
import signal
from pathlib import Path

from tdsuspension.studies.execution import default_evaluate

#: The study's controllers: the passive suspension and the delayed feedback at the paper's
#: harmonic optimum (rounded).
CONTROLLERS = """\
[[controller]]
name = "passive"
[[controller]]
name = "delay"
g = 18815.15
tau = 0.868
"""

#: A small, fast study: the paper's model on the harmonic road, exact line response.
HARMONIC = """
format = 1
name = "harmonic-load"
road = "harmonic"
evaluator = "spectral"
seed = 11
samples = 8
sampling = "lhs"
chunk = 4

[factors]
m_p = { distribution = "uniform", low = 50.0, high = 120.0 }
c2 = { values = [1000.0, 2000.0] }

""" + CONTROLLERS


def killing_evaluate(study, chunk, *, controller=None, marker: str, member: int):
    """Kill the worker process the first time it meets `member` (the marker file says
    whether it already did), else the default evaluation."""
    if controller is None and any(m.index == member for m in chunk) and not Path(marker).exists():
        Path(marker).write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return default_evaluate(study, chunk, controller=controller)


def failing_evaluate(study, chunk, *, controller=None, member: int, failing: int):
    """Raise for one case (member `member`, controller number `failing`)."""
    if any(m.index == member for m in chunk) and controller in (None, failing):
        raise RuntimeError(f"case of member {member} cannot be computed")
    return default_evaluate(study, chunk, controller=controller)


class Interrupt:
    """Ctrl-C after `after` chunks; counts the members it evaluated."""

    def __init__(self, after: int | None = None) -> None:
        self.after = after
        self.calls = 0
        self.members: list[int] = []

    def __call__(self, study, chunk, *, controller=None):
        if self.after is not None and self.calls >= self.after:
            raise KeyboardInterrupt
        self.calls += 1
        self.members.extend(m.index for m in chunk)
        return default_evaluate(study, chunk, controller=controller)
