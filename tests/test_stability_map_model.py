"""stability-map: the (g1, zeta2) plane is the paper's model's (another --model is refused in one
line); the (g, tau) plane takes any model (tests/test_stability_gain_delay_chart.py)."""

import subprocess
import sys
from pathlib import Path

from cli_helpers import HANG

CLI = str(Path(sys.executable).with_name("tdsuspension"))


def test_other_models_are_refused_in_one_line():
    for plane in ("g1-zeta2",):
        r = subprocess.run([CLI, "stability-map", "--plane", plane, "--model", "half-car"], capture_output=True,
                           text=True, timeout=HANG)
        assert r.returncode == 2 and r.stdout == ""
        assert len(r.stderr.strip().splitlines()) == 1 and "--model = 'half-car'" in r.stderr
        assert "Traceback" not in r.stderr


def test_the_papers_model_is_accepted():
    r = subprocess.run([CLI, "stability-map", "--plane", "g1-zeta2", "--model", "seat-quarter-car",
                        "--resolution", "5", "4"], capture_output=True, text=True, timeout=HANG)
    assert r.returncode == 0, r.stderr
