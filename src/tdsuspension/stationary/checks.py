"""The arguments every stationary analysis checks: the plant, the road's spectrum, the
batch of gains and delays, and the stability of each loop."""

from __future__ import annotations

import numpy as np

from .._validation import check_array, check_names
from ..errors import ParameterError, StabilityError
from ..plant import as_plant
from .road_spectrum import as_spectrum


def _check_stable(plant) -> None:
    """The quadrature needs a stable loop (else |H| is no steady state): the plant's own
    gains and delays through :func:`tdsuspension.stability.screen_loops`."""
    from ..stability.screen import screen_loops

    gains = [[c.gain for c in plant.channels]]
    delays = [[c.delay for c in plant.channels]]
    verdict = screen_loops(plant, gains, delays).verdict(0)
    if not verdict.stable:
        raise StabilityError(f"the loop is not allowed: it is not asymptotically stable (by the {verdict.method} "
                             "analysis); no stationary response")


def _batch_stable(plant, gains: np.ndarray, delays: np.ndarray) -> np.ndarray:
    """Each loop's verdict (:func:`tdsuspension.stability.screen_loops`: eigenvalues without
    an active delay, the vectorised exact test for one delayed channel, the several-delay
    analyses otherwise)."""
    from ..stability.screen import screen_loops

    return np.asarray(screen_loops(plant, gains, delays).stable, dtype=bool)


def _check_spectrum_arguments(plant, road):
    """The plant behind `plant` (:func:`~tdsuspension.plant.as_plant`) and the spectrum of
    `road` (a :class:`RoadSpectrum` or a :class:`~tdsuspension.road.RandomRoad`)."""
    return as_plant(plant), as_spectrum(road, argument="road")


def _batch_arguments(plant, spectrum, *, gains, delays, outputs, speed, stable):
    """Checked (names, gains, delays) of a batch; every loop stable (refused otherwise)."""
    names = list(plant.output_names if outputs is None else check_names("outputs", outputs, plant.output_names))
    if speed is not None:
        plant.contact_delays(speed)
    n_ch = len(plant.channels)
    gains = np.atleast_2d([c.gain for c in plant.channels] if gains is None else check_array("gains", gains))
    delays = np.atleast_2d([c.delay for c in plant.channels] if delays is None else check_array("delays", delays))
    if gains.size == 0 and n_ch:
        raise ParameterError(f"gains of shape {gains.shape} are not allowed: give at least one loop, (k >= 1, "
                             f"{n_ch})", parameter="gains", value=gains)
    for label, value in (("gains", gains), ("delays", delays)):
        if value.ndim != 2 or value.shape[1] != n_ch:
            raise ParameterError(f"{label} of shape {value.shape} is not allowed: must be (k, {n_ch}) "
                                 f"(one column per channel of {plant.name!r})")
    if gains.shape != delays.shape:
        raise ParameterError(f"gains of shape {gains.shape} and delays of shape {delays.shape} are not allowed: "
                             "must have the same shape")
    if not np.all(np.isfinite(gains)) or not np.all(np.isfinite(delays)) or np.any(delays < 0):
        raise ParameterError("gains and delays are not allowed: must be finite, delays >= 0 s")
    verdicts = _batch_stable(plant, gains, delays) if stable is None else np.asarray(stable, dtype=bool)
    if verdicts.shape != (len(gains),):
        raise ParameterError(f"stable of shape {verdicts.shape} is not allowed: must be ({len(gains)},)")
    if not verdicts.all():
        bad = int(np.flatnonzero(~verdicts)[0])
        raise StabilityError(f"loop {bad} (gains {gains[bad].tolist()}, delays {delays[bad].tolist()} s) is not "
                             "allowed: it is unstable; no stationary response")
    return names, gains, delays

