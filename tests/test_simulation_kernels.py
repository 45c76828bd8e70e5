"""The generic kernel's chunking (lane widths, threads) and the simulator's kernel choice."""

import numba
import numpy as np
import pytest

from tdsuspension import VehicleModel
from tdsuspension.models import full_car
from tdsuspension.road import MultisineRoad, RandomRoad, Sinusoids
from tdsuspension.simulation import ForceLaw, Simulator, simulate
from tdsuspension.simulation import kernel_generic, kernels

ROAD = MultisineRoad(Sinusoids(omega=[7.0, 19.0, 41.0], amplitude=[0.02, 0.006, 0.002], phase=[0.3, 1.1, 2.0]))


def _full_car_run(gains, delays, hold):
    plant = full_car()
    for name in ("front_left", "front_right", "rear_left", "rear_right"):
        plant = plant.with_channel(name, gain=1000.0, delay=0.05)
    return simulate(plant, ROAD, duration=0.6, dt=2e-3, speed=15.0, gains=gains, delays=delays, hold=hold,
                          check_stability=False)


@pytest.mark.parametrize("hold", ["linear", "cubic"])
def test_numbers_do_not_depend_on_lane_width_or_threads(hold):
    """20 particles run as 8 + 8 + 4 lanes on one thread, as 8 / 8 + 4 on two, and each
    alone in a 4-lane chunk: every particle's numbers bit for bit the same."""
    rng = np.random.default_rng(5)
    gains = rng.uniform(-3000.0, 3000.0, (20, 4))
    delays = rng.uniform(0.004, 0.1, (20, 4))
    threads = numba.get_num_threads()
    runs = []
    try:
        for n_threads in sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)}):
            numba.set_num_threads(n_threads)
            runs.append(_full_car_run(gains, delays, hold))
    finally:
        numba.set_num_threads(threads)
    assert np.max(np.abs(runs[0].states)) > 0
    for other in runs[1:]:
        np.testing.assert_array_equal(runs[0].states, other.states)
    for i in (0, 7, 16, 19):     # in an 8-lane chunk, and in the last (4-lane) one
        one = _full_car_run(gains[i], delays[i], hold)
        np.testing.assert_array_equal(runs[0].states[i], one.states[0])
        for name, values in one.outputs.items():
            np.testing.assert_array_equal(runs[0].outputs[name][i], values[0])


def test_the_two_lane_builds_have_their_own_cache_entries():
    """numba names a cache file after the qualified name: the 8- and the 4-lane build of the
    chunk must not share one (the second would load the first's code)."""
    kernels._kernel("generic")
    wide, small = kernel_generic._generic_chunk_, kernel_generic._generic_chunk_small_
    assert wide.py_func.__globals__["LANES"] == kernels.LANES
    assert small.py_func.__globals__["LANES"] == kernels.SMALL_LANES < kernels.LANES
    assert wide.py_func.__qualname__ != small.py_func.__qualname__


def test_safety_net_stops_a_diverging_lane_only():
    """An unstable particle beside stable ones in one chunk: it is stopped at the first node
    where a state component leaves the bound, its neighbours run on as they run without it."""
    road = RandomRoad.paper(seed=3, n_intervals=40)
    g = np.array([8000.0, 200000.0, 12000.0, 3000.0, 5000.0])
    tau = np.array([0.2, 0.1, 0.05, 0.4, 0.3])     # particle 1: an unstable loop
    make = lambda limit: Simulator(model=VehicleModel(), road=road, duration=2.0, dt=2e-3,  # noqa: E731
                                   check_stability=False, kernel="generic", divergence_limit=limit)
    free = make(None).run(g, tau)
    assert not free.diverged.any()
    stable = np.max(np.abs(free.states[[0, 2, 3, 4]]))
    assert np.max(np.abs(free.states[1])) > 10 * stable          # particle 1 grows
    limit = 2 * stable
    batch = make(limit).run(g, tau)
    assert batch.diverged.tolist() == [False, True, False, False, False]
    first = int(batch.valid_samples[1])                          # one sample per node
    assert np.max(np.abs(free.states[1, :first])) <= limit < np.max(np.abs(free.states[1, first]))
    np.testing.assert_array_equal(batch.states[1, :first], free.states[1, :first])
    assert not batch.states[1, first:].any()
    np.testing.assert_array_equal(batch.states[[0, 2, 3, 4]], free.states[[0, 2, 3, 4]])


@pytest.mark.parametrize("hold", ["linear", "cubic"])
def test_auto_runs_the_faster_kernel_for_each_particle(hold):
    """``kernel="auto"``: the generic kernel's numbers (bit for bit) where the force is
    explicit, the paper kernel's for a delay shorter than the step (its scalar implicit
    step is the faster one); the two agree to 1e-12."""
    rng = np.random.default_rng(3)
    g = rng.uniform(-30000.0, 30000.0, 6)
    tau = np.concatenate([rng.uniform(0.01, 0.8, 5), [0.0005]])
    road = RandomRoad.paper(seed=3, n_intervals=40)
    runs = {k: Simulator(model=VehicleModel(), road=road, duration=2.0, dt=2e-3, hold=hold, kernel=k,
                         check_stability=False).run(g, tau) for k in ("auto", "generic", "paper")}
    auto, generic, paper = runs["auto"], runs["generic"], runs["paper"]
    np.testing.assert_array_equal(auto.states[:5], generic.states[:5])
    np.testing.assert_array_equal(auto.states[5], paper.states[5])
    alone = Simulator(model=VehicleModel(), road=road, duration=2.0, dt=2e-3, hold=hold, kernel="generic",
                      check_stability=False).run(g[5:], tau[5:])
    np.testing.assert_array_equal(generic.states[5], alone.states[0])
    for i in range(5):            # not the paper kernel's rounding
        assert not np.array_equal(auto.states[i], paper.states[i])
    assert not np.array_equal(generic.states[5], paper.states[5])
    scale = np.max(np.abs(paper.states))
    assert np.max(np.abs(generic.states - paper.states)) <= 1e-12 * scale


@pytest.mark.parametrize("law", [ForceLaw(force_limit=300.0, state_gain=np.array([0, 0, 0, 0, 0, 0.0])),
                                 ForceLaw(force_limit=300.0, state_gain=np.array([0, 2000.0, 0, 0, 0, 0])),
                                 ForceLaw(state_gain=np.array([0, 2000.0, 0, 0, 0, 0]), dissipative_only=True)],
                         ids=["limiter", "limited-feedback", "dissipative"])
def test_auto_sends_a_force_that_depends_on_the_new_state_to_the_paper_kernel(law):
    """A limiter alone keeps the force explicit (generic kernel); a feedback inside the
    limiter or a dissipative device needs the implicit step (paper kernel); the kernels
    agree to 1e-12 either way."""
    road = RandomRoad.paper(seed=4, n_intervals=40)
    g, tau = np.array([15000.0, -8000.0]), np.array([0.3, 0.05])
    runs = {k: Simulator(model=VehicleModel(), road=road, duration=2.0, dt=2e-3, force_law=law, kernel=k,
                         check_stability=False).run(g, tau) for k in ("auto", "generic", "paper")}
    explicit = not np.any(law.state_gain) and not law.dissipative_only
    np.testing.assert_array_equal(runs["auto"].states, runs["generic" if explicit else "paper"].states)
    assert not np.array_equal(runs["generic"].states, runs["paper"].states)
    scale = np.max(np.abs(runs["paper"].states))
    assert np.max(np.abs(runs["generic"].states - runs["paper"].states)) <= 1e-12 * scale
