"""Every road of ``simulate --road`` in a study: harmonic (its frequency as a factor), the
paper's and ISO 8608 random roads, a bump and a measured profile; the spectral evaluator
refuses the transients by name."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cli_helpers import run_json
from studies_helpers import CONTROLLERS

from tdsuspension.errors import ParameterError
from tdsuspension.studies import parse_study, read_study, run_study

OUTPUTS = ("passenger_acceleration", "body_acceleration", "suspension_deflection", "tire_dynamic_load")

HEAD = '''format = 1
name = "roads"
{body}
''' + CONTROLLERS


def study(body: str, **kwargs):
    return parse_study(HEAD.format(body=body), **kwargs)


def test_a_bump_study_equals_simulate_on_the_same_bump():
    """The bump's options as ``simulate --road bump`` takes them, its speed a factor: each
    member's rows are the command's RMS and peaks for that bump and controller."""
    table = run_study(study('road = "bump"\nevaluator = "time"\nheight = 0.08\nlength = 3.0\n'
                            '[factors]\nspeed = { values = [8.0, 15.0] }'), workers=0)
    assert (table["status"] == "ok").all()
    for _, row in table.iterrows():
        args = ["simulate", "--road", "bump", "--height", "0.08", "--length", "3", "--speed", repr(row["speed"])]
        args += ["--controller", "passive"] if row["controller"] == "passive" else \
            ["--controller", "delay", "--g", "18815.15", "--tau", "0.868"]
        out = run_json(*args, "--json")
        for name in OUTPUTS:
            assert row[name] == pytest.approx(out["rms"][name], rel=1e-12), name
            assert row[f"peak_{name}"] == pytest.approx(out["peak"][name], rel=1e-12), name
    slow, fast = (table[(table["controller"] == "passive") & (table["speed"] == v)].iloc[0] for v in (8.0, 15.0))
    assert fast["peak_passenger_acceleration"] != slow["peak_passenger_acceleration"]


def test_a_measured_profile_of_the_harmonic_road_gives_its_exact_steady_state(tmp_path):
    """``road = "file"``: a CSV sampling 0.05 sin(6.6 t) every millisecond, relative to the
    study file; after the start-up transient its RMS is the harmonic road's exact steady
    state from the spectral evaluator (the file holds 1.5 MB: more than a text file's limit)."""
    t = np.arange(0.0, 30.0 + 5e-4, 1e-3)
    np.savetxt(tmp_path / "profile.csv", np.column_stack([t, 0.05 * np.sin(6.6 * t)]), delimiter=",",
               header="time,displacement", comments="")
    path = tmp_path / "roads.toml"
    settle = 30.0 - 15 * 2 * math.pi / 6.6     # the window holds 15 whole periods
    path.write_text(HEAD.format(body=f'road = "file"\nfile = "profile.csv"\nevaluator = "time"\nsettle = {settle!r}'))
    measured = run_study(read_study(path), workers=0).set_index("controller")
    exact = run_study(study('road = "harmonic"'), workers=0).set_index("controller")
    for label in ("passive", "delay"):
        assert measured.loc[label, "status"] == "ok"
        for name in OUTPUTS:
            # (the resonator all but cancels the body's motion: its residue is the transient's)
            assert measured.loc[label, name] == pytest.approx(
                exact.loc[label, name], rel=2e-3, abs=2e-3 * exact.loc["passive", name]), (label, name)


def test_the_harmonic_roads_frequency_and_amplitude_as_factors():
    """``omega`` as a factor: each member's passive RMS is its own road's exact line
    response, the one a study at that fixed omega gives (amplitude scales it linearly)."""
    table = run_study(study('road = "harmonic"\namplitude = 0.02\n[factors]\nomega = { values = [4.0, 9.0] }'),
                      workers=0)
    for omega in (4.0, 9.0):
        fixed = run_study(study(f'road = "harmonic"\nomega = {omega}'), workers=0).set_index("controller")
        row = table[(table["omega"] == omega) & (table["controller"] == "passive")].iloc[0]
        for name in OUTPUTS:
            assert row[name] == pytest.approx(fixed.loc["passive", name] * 0.02 / 0.05, rel=1e-12)
    a, b = (table[(table["omega"] == w) & (table["controller"] == "passive")].iloc[0] for w in (4.0, 9.0))
    assert a["passenger_acceleration"] != pytest.approx(b["passenger_acceleration"], rel=1e-3)


def test_an_iso_road_with_its_band_against_the_stationary_rms():
    """``road_class`` and ``band`` as ``simulate``'s: the spectral passive RMS is the
    stationary RMS of that ISO 8608 road's spectrum (adaptive quadrature)."""
    from tdsuspension.models import load_model
    from tdsuspension.road import RandomRoad
    from tdsuspension.stationary import RoadSpectrum, stationary_rms

    table = run_study(study('road = "random"\nroad_class = "D"\nband = [0.5, 12.0]\nspeed = 15.0'), workers=0)
    row = table[table["controller"] == "passive"].iloc[0]
    road = RandomRoad.iso8608("D", 15.0, f_min=0.5, f_max=12.0)
    reference = stationary_rms(load_model("seat-quarter-car"), RoadSpectrum.of_road(road), speed=15.0)
    for name in OUTPUTS:
        assert row[name] == pytest.approx(reference.rms[name], rel=1e-7), name


@pytest.mark.parametrize("body, fragment", [
    ('road = "bump"', "road = 'bump' is not allowed: has no steady state for evaluator = 'spectral'"),
    ('road = "file"\nfile = "x.csv"', "road = 'file' is not allowed: has no steady state"),
    ('road = "random"\nheight = 0.1', "height = 0.1 is not allowed: belongs to road = 'bump'"),
    ('road = "harmonic"\nband = [1.0, 8.0]', "band = [1.0, 8.0] is not allowed: belongs to road = 'random'"),
    ('road = "random"\nroad_class = "Z"', "road_class = 'Z' is not allowed"),
    ('road = "bump"\nevaluator = "time"\nlength = -2.0', "length = -2.0 is not allowed"),
    ('road = "random"\n[factors]\nomega = { values = [5.0] }',
     "factors.omega is not allowed with road = 'random': omega belongs to road = 'harmonic'"),
    ('road = "file"\nevaluator = "time"\nfile = "missing.csv"', "missing.csv"),
    ('model = "quarter-car"\nroad = "file"\nevaluator = "time"\nfile = "x.csv"',
     "road = 'file' is not allowed with model 'quarter-car'"),
])
def test_bad_roads_are_refused_in_one_line_naming_the_entry(body, fragment):
    with pytest.raises(ParameterError) as info:
        study(body)
    assert fragment in str(info.value) and "\n" not in str(info.value)


#: Members of one half car on harmonic roads of three frequencies, the front delay drifting:
#: they share the plant and speed, so their loops (one chunk) are one batch of the transfer function.
SHARED = '''format = 1
name = "shared-plant"
model = "half-car"
road = "harmonic"
speed = 15.0
chunk = 27
[factors]
omega = { values = [4.0, 7.0, 11.0] }
"d.tau" = { values = [0.9, 1.0, 1.1], relative = true }
[[controller]]
name = "passive"
[[controller]]
name = "delay"
label = "d"
channel = "front"
g = -3000.0
tau = 0.05
[[controller]]
name = "passive"
label = "again"
'''


@pytest.mark.parametrize("spread", [None, 0])
def test_members_of_one_plant_on_harmonic_roads_against_the_plants_own_line_response(monkeypatch, spread):
    """Each row against ``plant_transfer_function`` of that case alone (the channel set on the
    plant, its own gain and delay) at the member's frequency, batched in one call and (spread
    0) one call per frequency; the second passive controller is the reference's loop."""
    from tdsuspension.frequency import plant_transfer_function
    from tdsuspension.models import load_model
    from tdsuspension.studies import evaluators

    if spread is not None:
        monkeypatch.setattr(evaluators, "_HARMONIC_SPREAD", spread)
    table = run_study(parse_study(SHARED), workers=0)
    assert (table["status"] == "ok").all() and len(table) == 27
    names = list(load_model("half-car").output_names)
    for _, row in table.iterrows():
        plant = load_model("half-car")
        if row["controller"] == "d":
            plant = plant.with_channel("front", gain=-3000.0, delay=0.05 * row["d.tau"])
        h = plant_transfer_function(plant, [row["omega"]], outputs=names, speed=15.0)
        for name in names:
            amplitude = 0.05 * abs(h[name][0])
            assert row[f"peak_{name}"] == pytest.approx(amplitude, rel=1e-12, abs=1e-300), (row["case"], name)
            assert row[name] == pytest.approx(amplitude / math.sqrt(2.0), rel=1e-12, abs=1e-300)
    again = table[table["controller"] == "again"].set_index("member")
    passive = table[table["controller"] == "passive"].set_index("member")
    assert np.allclose(again["objective"], 1.0, rtol=1e-14, atol=0) and (again[names] == passive[names]).all().all()
