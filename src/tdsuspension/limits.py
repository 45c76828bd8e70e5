"""Upper (and lower) limits on magnitudes, sizes and horizons, in one place.

Every input is checked against these bounds where it is built; the error names the
parameter (or command-line option), its value and the limit. The bounds are generous on
purpose -- physically, by orders of magnitude beyond any road vehicle -- and exist so that
no accepted input can overflow a float, exhaust the memory or run for hours.

Vehicle parameters (:class:`~tdsuspension.models.paper.SeatQuarterCarParameters`, :class:`~tdsuspension.paper.parameters.VehicleParameters`)
    masses in [1e-3, 1e7] kg; stiffnesses in [1, 1e10] N/m; dampings in [0, 1e8] N s/m.
    (With these the natural frequencies stay below ~1e7 rad/s and the characteristic
    polynomials' coefficients within a few hundred orders of magnitude of each other, which
    the exact stability analysis and the floating-point solvers handle.)
Delayed feedback (:class:`~tdsuspension.plant.Channel`, :class:`~tdsuspension.paper.vehicle.DelayedFeedback`)
    ``|g| <= 1e8`` (N/m, or N s/m for a velocity sensor: 500 times the paper's tyre
    stiffness), ``0 <= tau <= 100`` s.
Stability analysis
    at most 1e6 critical delays walked up to the last possible stability switch or
    listed up to ``tau_max`` (``tau_max <= 100`` s); the spectral method never uses more
    than its ``n_max`` collocation intervals.
Frequency grids
    angular frequencies in [1e-6, 1e7] rad/s, at most 200 000 points.
Roads
    displacements (amplitude, bump height, profile samples) up to 1e3 m; frequencies up
    to 1e6 rad/s; random roads of at most 10 000 sines, speeds up to 1e3 m/s.
Simulation
    at most 5e6 steps per run; the arrays of one run (states, outputs, history of the
    delayed signal) at most 4 GiB.
Stability charts
    (g, tau): at most 2000 points per axis and 1e6 in all, at most 1e6 points on the
    critical-delay curves; the spectral-abscissa grid (one eigenvalue problem per point)
    at most 200 per axis. (g1, zeta2): at most 2000 per axis and 40 000 in all (an exact
    sign list per point, about 1 ms each).
Optimisation
    at most 10 000 particles and 100 000 iterations.
Design studies
    at most 1e7 cases; a robust design (``optimize --population``) at most
    ``MAX_EVALUATIONS`` in all, particles x iterations x members; a study's ``optimised``
    controllers at most ``MAX_EVALUATIONS`` per case and ``MAX_STUDY_EVALUATIONS`` in all
    (members x particles x iterations, summed over them); the time evaluator at most
    ``MAX_SIMULATION_STEPS`` per run and ``MAX_STUDY_STEPS`` in all (cases x steps).
"""

from __future__ import annotations

__all__ = [
    "MASS_RANGE", "STIFFNESS_RANGE", "DAMPING_RANGE", "MAX_GAIN", "MAX_DELAY",
    "MAX_CRITICAL_DELAYS", "OMEGA_RANGE", "MAX_FREQUENCY_POINTS", "MAX_ROAD_DISPLACEMENT",
    "MAX_ROAD_OMEGA", "MAX_ROAD_LINES", "MAX_SPEED", "MAX_SIMULATION_STEPS",
    "MAX_SIMULATION_BYTES", "MAX_CHART_AXIS", "MAX_CHART_POINTS", "MAX_ABSCISSA_AXIS",
    "MAX_REGION_MAP_POINTS",
    "MAX_PARTICLES", "MAX_ITERATIONS", "MAX_EVALUATIONS", "MAX_OPTIMIZER_STEPS",
    "MAX_STUDY_EVALUATIONS", "MAX_STUDY_STEPS",
]

#: Masses m_p, m_s, m_u, kg (inclusive).
MASS_RANGE = (1e-3, 1e7)
#: Stiffnesses k1, k2, k3, N/m (inclusive).
STIFFNESS_RANGE = (1.0, 1e10)
#: Dampings c1, c2, N s/m (inclusive).
DAMPING_RANGE = (0.0, 1e8)
#: Largest ``|g|`` of the delayed feedback, N/m (N s/m for velocity sensors).
MAX_GAIN = 1e8
#: Largest delay tau (and tau_max of an analysis or chart), s.
MAX_DELAY = 100.0
#: Largest number of critical delays an analysis walks or lists.
MAX_CRITICAL_DELAYS = 1_000_000
#: Angular frequencies of a frequency grid, rad/s (inclusive).
OMEGA_RANGE = (1e-6, 1e7)
#: Largest number of points of a frequency grid.
MAX_FREQUENCY_POINTS = 200_000
#: Largest road displacement (harmonic amplitude, bump height, profile sample), m.
MAX_ROAD_DISPLACEMENT = 1e3
#: Largest angular frequency of a road's sinusoid, rad/s.
MAX_ROAD_OMEGA = 1e6
#: Largest number of sines of a random road.
MAX_ROAD_LINES = 10_000
#: Largest vehicle speed, m/s.
MAX_SPEED = 1e3
#: Largest number of steps of one simulation.
MAX_SIMULATION_STEPS = 5_000_000
#: Largest memory of the arrays of one simulation run, bytes.
MAX_SIMULATION_BYTES = 4 * 2**30
#: Largest number of points along one axis of a stability chart.
MAX_CHART_AXIS = 2000
#: Largest number of points of a stability chart.
MAX_CHART_POINTS = 1_000_000
#: Largest number of points of a (g1, zeta2) region map.
MAX_REGION_MAP_POINTS = 40_000
#: Largest number of points along one axis of the spectral-abscissa grid.
MAX_ABSCISSA_AXIS = 200
#: Largest swarm of the optimisers.
MAX_PARTICLES = 10_000
#: Largest number of optimiser iterations.
MAX_ITERATIONS = 100_000
#: Largest budget of one optimiser run, particles x iterations (the paper's: 4000).
MAX_EVALUATIONS = 2_000_000
#: Largest work of one time-domain optimiser run, evaluations x simulation steps (the
#: paper's: 8e7; this cap is a few minutes at the simulator's batch rate).
MAX_OPTIMIZER_STEPS = 1e10
#: Largest work of a study's ``optimised`` controllers, members x particles x iterations
#: summed over them (about 1e5 core-seconds at the spectral evaluator's ~10 ms a design:
#: an hour on a cluster of 32 cores).
MAX_STUDY_EVALUATIONS = 1e7
#: Largest work of a study on the time evaluator, cases x simulation steps (about 2e5
#: core-seconds at the simulator's ~2 us a step).
MAX_STUDY_STEPS = 1e11
