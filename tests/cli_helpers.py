"""Run the real console script (not main() in-process), as a user would."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(sys.executable).parent / "tdsuspension"


def command() -> list[str]:
    if SCRIPT.exists():
        return [str(SCRIPT)]
    found = shutil.which("tdsuspension")
    if found:
        return [found]
    raise RuntimeError("the tdsuspension console script is not installed; run `pip install -e .`")


def run_cli(*args: str, cwd=None, timeout: float = 300) -> subprocess.CompletedProcess:
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(command() + list(args), capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, env=env)


def run_json(*args: str, **kwargs) -> dict:
    proc = run_cli(*args, "--json", **kwargs)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def assert_one_line_error(proc: subprocess.CompletedProcess, *fragments: str) -> None:
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    assert lines[0].startswith("tdsuspension: error: ")
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
