"""The closed-loop transfer function against a 40-digit reference (tests/mp_reference.py).

A deflection or a tyre load at a low frequency is a small difference of two displacements
of almost the road's size (at 1e-3 rad/s the paper's tyre deflection is 1e-10 of the
wheel's displacement): formed from the displacements in double precision it keeps about
eight digits. Every output of the paper's model and of the half car (wheelbase delay
included), passive and with delayed channels, must agree with the reference to 1e-12
relative from 1e-3 to 1e3 rad/s.
"""

import numpy as np
import pytest

from mp_reference import reference_transfer_function
from tdsuspension.frequency import channel_responses, transfer_function, point_accelerations
from tdsuspension.models import load_model
from tdsuspension.scenarios import PAPER_HARMONIC_OPTIMUM, PAPER_RANDOM_OPTIMUM

OMEGA = np.geomspace(1e-3, 1e3, 25)
RTOL = 1e-12

CASES = {
    "paper-passive": ("seat-quarter-car", [0.0], [0.0]),
    "paper-harmonic-optimum": ("seat-quarter-car", [PAPER_HARMONIC_OPTIMUM[0]], [PAPER_HARMONIC_OPTIMUM[1]]),
    "paper-random-optimum": ("seat-quarter-car", [PAPER_RANDOM_OPTIMUM[0]], [PAPER_RANDOM_OPTIMUM[1]]),
    "half-car-passive": ("half-car", [0.0, 0.0], [0.0, 0.0]),
    "half-car-channels": ("half-car", [-21657.8, -82967.4], [0.03, 0.05]),
}


def _assert_close(got, ref, label):
    for name, expected in ref.items():
        zero = expected == 0
        assert np.all(got[name][zero] == 0), (label, name)
        error = np.abs(got[name][~zero] - expected[~zero]) / np.abs(expected[~zero])
        assert error.max(initial=0.0) < RTOL, (label, name, float(error.max()), OMEGA[~zero][np.argmax(error)])


@pytest.fixture(scope="module")
def references():
    return {label: reference_transfer_function(load_model(model), OMEGA, gains=g, delays=t)
            for label, (model, g, t) in CASES.items()}


@pytest.mark.parametrize("label", list(CASES))
def test_every_output_agrees_with_the_40_digit_reference(references, label):
    model, g, t = CASES[label]
    got = transfer_function(load_model(model), OMEGA, gains=np.array(g), delays=np.array(t))
    _assert_close(got, references[label], label)


@pytest.mark.parametrize("label", ["paper-harmonic-optimum", "paper-random-optimum"])
def test_the_one_channel_parts_agree_with_the_40_digit_reference(references, label):
    model, g, t = CASES[label]
    parts = channel_responses(load_model(model), OMEGA)
    _assert_close(parts.closed_loop(g[0], t[0]), references[label], label)


def test_a_batch_of_gains_reads_each_member_as_alone(references):
    """The choice of the form is made per member and frequency: a batch gives each
    member's own values."""
    plant = load_model("seat-quarter-car")
    labels = ["paper-passive", "paper-harmonic-optimum", "paper-random-optimum"]
    gains = np.array([CASES[k][1] for k in labels])
    delays = np.array([CASES[k][2] for k in labels])
    got = transfer_function(plant, OMEGA, gains=gains, delays=delays)
    for i, label in enumerate(labels):
        _assert_close({k: v[i] for k, v in got.items()}, references[label], label)


def test_point_accelerations_are_the_acceleration_outputs(references):
    plant = load_model("half-car")
    got = point_accelerations(plant, OMEGA, points=["body"], gains=np.zeros(2), delays=np.zeros(2))
    _assert_close({"body_acceleration": got["body"]},
                  {"body_acceleration": references["half-car-passive"]["body_acceleration"]}, "half-car-passive")
