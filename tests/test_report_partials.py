"""A run of ``reproduce`` killed by SIGKILL leaves its ``.NAME.partial-*`` directory; the next
run into the same target removes it (it holds the target's lock, so no live run is writing
it) and touches nothing else."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from tdsuspension.paper.report.document import Section
from tdsuspension.paper.report.reproduce import PARTIAL_MARKER, Stage, reproduce

pytestmark = pytest.mark.skipif(os.name != "posix", reason="SIGKILL and flock are POSIX")


def _tiny(ctx):
    ctx.results["tiny"] = {"seed": ctx.seed}
    return Section("Tiny").add("a tiny stage")


STAGES = [Stage("tiny", "tiny", _tiny)]

_KILLED_RUN = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from tdsuspension.paper.report.document import Section
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    def slow(ctx):
        (ctx.workdir / "figures").mkdir()
        (ctx.workdir / "figures" / "half.png").write_bytes(b"x")
        Path(sys.argv[2]).write_text("started")
        time.sleep(120)
        return Section("Slow")

    reproduce(sys.argv[1], quick=True, stages=[Stage("slow", "slow", slow)])
""")


def _partials(parent):
    return sorted(p.name for p in parent.iterdir() if ".partial-" in p.name)


def test_a_partial_left_by_sigkill_is_removed_by_the_next_run(tmp_path):
    target, flag = tmp_path / "results", tmp_path / "started"
    proc = subprocess.Popen([sys.executable, "-c", _KILLED_RUN, str(target), str(flag)])
    try:
        deadline = time.monotonic() + 120
        while not flag.exists():
            assert proc.poll() is None and time.monotonic() < deadline, "the run did not start"
            time.sleep(0.05)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert len(_partials(tmp_path)) == 1           # what SIGKILL leaves
    (tmp_path / "mine.txt").write_text("keep")      # a file of the user's beside the target
    lines = []
    reproduce(target, quick=True, stages=STAGES, progress=lines.append)
    assert _partials(tmp_path) == []
    # the killed run's lock file stays (flock released it; a lock file is removed by the run that made it)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".results.lock", "mine.txt", "results", "started"]
    assert (tmp_path / "mine.txt").read_text() == "keep"
    assert any("removed" in line and ".partial-" in line for line in lines)
    assert not (target / PARTIAL_MARKER).exists()
    assert PARTIAL_MARKER not in (target / "results.json").read_text()


def test_an_entry_with_a_partial_name_but_no_marker_is_named_and_kept(tmp_path):
    target = tmp_path / "results"
    stranger = tmp_path / ".results.partial-notours1"
    stranger.mkdir()
    (stranger / "data.csv").write_text("1,2\n")
    crafted = tmp_path / ".results.partial-abcd1234"      # as the tool makes one
    crafted.mkdir()
    (crafted / PARTIAL_MARKER).write_text("tdsuspension-reproduction\n")
    (crafted / "report.md").write_text("half")
    lines = []
    reproduce(target, quick=True, stages=STAGES, progress=lines.append)
    assert not crafted.exists()
    assert (stranger / "data.csv").read_text() == "1,2\n"
    assert any(str(stranger) in line and "not removed" in line for line in lines)


def test_a_stage_refusing_a_derived_value_names_the_vehicle_not_the_value_as_typed(tmp_path):
    """A value a stage derives for another vehicle (a resonator gain beyond the limits) is no
    option the user typed: the refusal names the vehicle, and the command line its --set."""
    from tdsuspension.paper import VehicleParameters
    from tdsuspension.errors import ParameterError

    def derived(ctx):
        raise ParameterError("g = -1000000000.049 is not allowed: |g| must be <= 1e+08", parameter="g")

    with pytest.raises(ParameterError) as info:
        reproduce(tmp_path / "r", quick=True, stages=[Stage("opt", "optimisation", derived)],
                  parameters=VehicleParameters(k2=1e9))
    message = str(info.value)
    assert message.startswith("the vehicle with k2 = 1e+09 is not allowed for the report: its stage 'optimisation'")
    assert info.value.parameter == "parameters"
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.endswith(".lock")) == []
