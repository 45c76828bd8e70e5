"""A study's ``delay`` controller that sets several channels (``g_NAME`` / ``tau_NAME``):
each row against the stationary response and the exact stability analysis of the same
plant with those channels set one by one through ``Plant.with_channel``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tdsuspension.errors import ParameterError
from tdsuspension.models import load_model
from tdsuspension.road import RandomRoad
from tdsuspension.stability.plant_stability import analyze_plant_stability
from tdsuspension.frequency import plant_transfer_function
from tdsuspension.stationary import RoadSpectrum, stationary_rms_batch
from tdsuspension.studies import parse_study, run_study
from tdsuspension.studies.evaluators import BAND_RTOL, columns

G_FRONT, TAU_FRONT, G_REAR, TAU_REAR = 20000.0, 0.05, -100000.0, 0.074
#: Multipliers of the rear delay (``both.tau_rear``, relative): the loop is stable at the
#: first ones and unstable at the last.
TAU_REAR_FACTORS = (0.85, 1.0, 1.15, 2.0)
SPEED = 15.0
OBJECTIVE = list(dict(load_model("half-car").objective.weights))

STUDY = f'''format = 1
name = "axles"
model = "half-car"
road = "random"
road_class = "C"
speed = {SPEED!r}
[factors]
"both.tau_rear" = {{ values = {list(TAU_REAR_FACTORS)!r}, relative = true }}
[[controller]]
name = "passive"
[[controller]]
name = "delay"
label = "front-only"
g = {G_FRONT!r}
tau = {TAU_FRONT!r}
channel = "front"
[[controller]]
name = "delay"
label = "both"
g_front = {G_FRONT!r}
tau_front = {TAU_FRONT!r}
g_rear = {G_REAR!r}
tau_rear = {TAU_REAR!r}
'''


@pytest.fixture(scope="module")
def table():
    return run_study(parse_study(STUDY), workers=0)


def adaptive_rms(plant, spectrum, names) -> dict[str, float]:
    """``sqrt(int |H(2 pi f)|^2 G(f) df)`` by adaptive quadrature of the plant's own transfer
    function (its channels as set), split at each decade inside the band."""
    from scipy.integrate import quad_vec

    def integrand(f):
        h = plant_transfer_function(plant, [2 * math.pi * f], outputs=names, speed=SPEED)
        return np.array([abs(h[k][0]) ** 2 for k in names]) * float(spectrum.psd(f))

    lo, hi = spectrum.f_min, spectrum.f_max
    edges = [lo, *(f for f in (0.1, 1.0, 10.0, 100.0) if lo < f < hi), hi]
    total = sum(quad_vec(integrand, a, b, epsrel=1e-10, epsabs=0.0, limit=5000)[0] for a, b in zip(edges, edges[1:]))
    return {k: math.sqrt(v) for k, v in zip(names, total)}


def reference_plant(tau_rear: float):
    return (load_model("half-car").with_channel("front", gain=G_FRONT, delay=TAU_FRONT)
            .with_channel("rear", gain=G_REAR, delay=tau_rear))


def test_every_row_is_the_stationary_rms_of_the_plant_with_both_channels_set(table):
    """Each ``both`` row: the RMS of the half car with its front and rear channels set by
    ``with_channel`` (the rear delay times the member's factor), from the same panel
    quadrature to 1e-12 and from the adaptive quadrature to 1e-7; its ``stable`` is the
    exact analysis's; the factor moves the rear delay alone."""
    road = RandomRoad.iso8608("C", SPEED)
    spectrum = RoadSpectrum.of_road(road)
    outputs = list(load_model("half-car").output_names)
    rows = table[table["controller"] == "both"]
    assert sorted(rows["both.tau_rear"]) == sorted(TAU_REAR_FACTORS)
    seen = set()
    for _, row in rows.iterrows():
        tau_rear = TAU_REAR * row["both.tau_rear"]
        assert (row["g_front"], row["tau_front"], row["g_rear"]) == (G_FRONT, TAU_FRONT, G_REAR)
        assert row["tau_rear"] == pytest.approx(tau_rear, rel=1e-15)
        assert math.isnan(row["g"]) and math.isnan(row["tau"])
        plant = reference_plant(tau_rear)
        stable = analyze_plant_stability(plant).stable
        assert bool(row["stable"]) == stable
        seen.add(stable)
        if not stable:
            assert row["status"] == "unstable" and math.isnan(row["body_acceleration"])
            continue
        assert row["status"] == "ok"
        same = stationary_rms_batch(plant, spectrum, speed=SPEED, rtol=BAND_RTOL)   # screens the loop itself
        for name in outputs:
            assert row[name] == pytest.approx(same.rms[name][0], rel=1e-12), name
        for name, value in adaptive_rms(plant, spectrum, OBJECTIVE).items():
            assert row[name] == pytest.approx(value, rel=1e-6), name
    assert seen == {True, False}


def test_one_channel_rows_keep_g_and_tau_and_the_factor_leaves_them(table):
    """The one-channel controller's row: ``g``, ``tau`` as before, NaN in the channel
    columns (a study without a several-channel controller has none); the ``both`` factor
    does not reach it (the same RMS in every member)."""
    assert columns(parse_study(STUDY))[columns(parse_study(STUDY)).index("tau") + 1:][:4] == [
        "g_front", "tau_front", "g_rear", "tau_rear"]
    rows = table[table["controller"] == "front-only"]
    assert (rows["g"] == G_FRONT).all() and (rows["tau"] == TAU_FRONT).all()
    assert rows[["g_front", "tau_front", "g_rear", "tau_rear"]].isna().all().all()
    assert list(table.columns) == columns(parse_study(STUDY))
    text = STUDY.split('[[controller]]\nname = "delay"\nlabel = "both"')[0]
    one_channel = parse_study(text.replace('"both.tau_rear"', '"front-only.tau"'))
    assert not any(c.startswith(("g_", "tau_")) for c in columns(one_channel))
    plant = load_model("half-car").with_channel("front", gain=G_FRONT, delay=TAU_FRONT)
    reference = stationary_rms_batch(plant, RoadSpectrum.of_road(RandomRoad.iso8608("C", SPEED)), speed=SPEED,
                                     rtol=BAND_RTOL)
    for value in rows["body_acceleration"]:
        assert value == pytest.approx(reference.rms["body_acceleration"][0], rel=1e-12)


BASE = '''format = 1
name = "axles"
model = "{model}"
road = "random"
[[controller]]
name = "delay"
label = "both"
'''


@pytest.mark.parametrize("body, fragment", [
    ('g = 1000.0\ntau = 0.1\ng_front = 1000.0\ntau_front = 0.1',
     "controller 'both': g is not allowed with g_front"),
    ('channel = "front"\ng_front = 1000.0\ntau_front = 0.1',
     "controller 'both': channel is not allowed with g_front"),
    ('g_front = 1000.0\ntau_front = 0.1\ng_middle = 5.0\ntau_middle = 0.1',
     "controller 'both': g_middle is not allowed: model 'half-car' has no channel 'middle'; its channels are "
     "front, rear"),
    ('g_front = 1000.0\ntau_front = 0.1\ng_rear = 5.0',
     "controller 'both': g_rear is not allowed without tau_rear"),
    ('g_front = 1000.0\ntau_front = 0.1\ntau_rear = 0.2',
     "controller 'both': tau_rear is not allowed without g_rear"),
    ('g_front = 1000.0\ntau_front = -0.1', "controller 'both' tau_front = -0.1"),
    ('g_front = 1000.0\ntau_front = 0.1\n[factors]\n"both.g" = { values = [1.0] }',
     "factors.both.g is not allowed: controller 'both' (delay) has parameters g_front, tau_front"),
])
def test_bad_channel_controllers_are_refused_in_one_line_naming_the_entry(body, fragment):
    # a [factors] table must come before the [[controller]] array's table it would join
    head, _, factors = body.partition("[factors]")
    text = BASE.format(model="half-car").replace("[[controller]]", (f"[factors]{factors}\n" if factors else "")
                                                 + "[[controller]]") + head
    with pytest.raises(ParameterError) as info:
        parse_study(text)
    message = str(info.value)
    assert message.startswith("study: ") and fragment in message and "\n" not in message, message


def test_the_cli_refuses_an_unknown_channel_with_exit_2(tmp_path):
    from cli_helpers import run_cli

    path = tmp_path / "axles.toml"
    path.write_text(BASE.format(model="half-car") + "g_middle = 5.0\ntau_middle = 0.1\n")
    result = run_cli("study", "run", str(path), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert "controller 'both': g_middle is not allowed" in result.stderr
    assert not (tmp_path / "out").exists()


def test_a_one_channel_robust_design_refuses_a_several_channel_starting_design():
    """Without tune the robust design is over one channel's (g, tau): a controller that sets
    several channels is refused (with tune it is the starting design:
    tests/test_studies_robust_channels.py)."""
    from tdsuspension.studies.robust import optimize_population

    head, _, rest = STUDY.partition('[[controller]]\nname = "delay"\nlabel = "front-only"')
    study = parse_study(head + "[[controller]]" + rest.partition("[[controller]]")[2])
    with pytest.raises(ParameterError) as info:
        optimize_population(study)
    assert "controller 'both' sets several channels (front, rear)" in str(info.value)


#: The time evaluator on a harmonic road of period 1 s: 4 whole periods after the transient.
TIMED = '''format = 1
name = "axles-timed"
model = "half-car"
road = "harmonic"
omega = 6.283185307179586
evaluator = "{evaluator}"
{run}[factors]
body = {{ values = [600.0, 800.0] }}
speed = {{ values = [15.0] }}
[[controller]]
name = "passive"
[[controller]]
name = "delay"
label = "both"
g_front = 4000.0
tau_front = 0.05
g_rear = -3000.0
tau_rear = 0.07
'''
RUN = "duration = 10.0\nsettle = 6.0\ndt = 0.002\n"
TIMED_OUTPUTS = ("body_acceleration", "body_pitch_acceleration", "front_suspension_deflection",
                 "rear_tire_dynamic_load", "front_force", "rear_force")


def test_time_evaluator_rows_of_a_several_channel_controller_against_simulate_plant_and_the_steady_state():
    """Each row of the time evaluator (controllers in one batch of the plant simulator) against
    ``simulate_plant`` of that case alone (the member's vehicle, both channels set through
    ``Plant.with_channel``, the wheelbase delay at the member's speed), and against the
    spectral evaluator's exact line response once the start-up transient has decayed."""
    from tdsuspension.road import HarmonicRoad
    from tdsuspension.simulation import simulate_plant

    timed = run_study(parse_study(TIMED.format(evaluator="time", run=RUN)), workers=0)
    exact = run_study(parse_study(TIMED.format(evaluator="spectral", run="")), workers=0)
    assert (timed["status"] == "ok").all() and (exact["status"] == "ok").all() and len(timed) == 4
    road = HarmonicRoad(amplitude=0.05, omega=2 * math.pi)
    for (_, row), (_, steady) in zip(timed.iterrows(), exact.iterrows()):
        plant = load_model("half-car").with_values({"body": row["body"]})
        if row["controller"] == "both":
            assert (row["g_front"], row["tau_rear"]) == (4000.0, 0.07)
            plant = plant.with_channel("front", gain=4000.0, delay=0.05).with_channel("rear", gain=-3000.0,
                                                                                       delay=0.07)
        alone = simulate_plant(plant, road, duration=10.0, dt=0.002, speed=15.0, outputs=list(TIMED_OUTPUTS),
                               keep_states=False)
        window = alone.time >= 6.0
        for name in TIMED_OUTPUTS:
            if name.endswith("_force") and row["controller"] == "passive":
                continue
            x = alone.outputs[name][0, window]
            assert row[name] == pytest.approx(math.sqrt(np.mean(x**2)), rel=1e-12), (row["controller"], name)
            assert row[f"peak_{name}"] == pytest.approx(np.max(np.abs(x)), rel=1e-12), (row["controller"], name)
            # the steady state: the RMS of a sine over whole periods, its amplitude
            assert row[name] == pytest.approx(steady[name], rel=2e-3), (row["controller"], name)
            assert row[f"peak_{name}"] == pytest.approx(steady[f"peak_{name}"], rel=2e-3), (row["controller"], name)
        assert row["objective"] == pytest.approx(steady["objective"], rel=2e-3)
    # the two channels change the response, so the comparisons are not of the passive loop twice
    both, passive = (exact[exact["controller"] == c]["body_pitch_acceleration"].iloc[0] for c in ("both", "passive"))
    assert abs(both / passive - 1) > 0.05
