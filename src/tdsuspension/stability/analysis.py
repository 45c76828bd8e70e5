"""The stability of any plant's delayed loop: one entry point, one record.

:func:`analyze_stability` picks the method by the loop's structure -- one active channel:
the exact stability-switch analysis of ``P + Q e^{-s tau}`` (:mod:`.switching`); several
channels sharing one delay: the exact crossing analysis of :mod:`.equal_delays`; distinct
delays, or a plant above the exact characteristic's size: the spectral method of
:mod:`.delays`. In every case the rightmost roots come from collocation and Newton and the
number of roots with ``Re s > 0`` is checked by the argument principle; disagreements are
reported. Batches of loops: :func:`.screen.screen_loops`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from ..plant import as_plant
from .delays import ArgumentCount, argument_principle_count, channel_roots, channel_system
from .margins import Margin, StabilityMargins

__all__ = ["StabilityAnalysis", "analyze_stability", "stability_margins", "active_channels", "METHODS", "VERDICTS", "stability_method"]

#: The verdicts of :attr:`StabilityAnalysis.verdict`.
VERDICTS = {
    "stable": "every characteristic root has Re s < 0",
    "unstable": "at least one characteristic root has Re s > 0",
    "not asymptotically stable": "no root with Re s > 0, but one on the imaginary axis (or the methods do not "
                                 "confirm a stable count)",
}

#: The exact or numerical path that decides the verdict, by the loop's delays.
METHODS = {
    "one delay": "exact stability-switch analysis of P(s) + Q(s) e^{-s tau} (one active channel)",
    "equal delays": "exact crossing analysis with one common delay (resultant in z = e^{-s tau})",
    "several delays": "spectral collocation with Newton refinement, checked by the argument principle",
    "spectral": "spectral collocation with Newton refinement, checked by the argument principle (a plant "
                "above the exact characteristic's degree limit, MAX_EXACT_DEGREE)",
}


def active_channels(plant) -> tuple:
    """The channels with a nonzero gain."""
    return tuple(c for c in plant.channels if c.gain != 0)


def stability_method(plant) -> str:
    """The analysis that decides a plant's loop at its channels' delays, a key of :data:`METHODS`:
    ``"one delay"`` (at most one active channel), ``"equal delays"`` (every active channel
    with one delay), ``"several delays"``, or ``"spectral"`` for a plant whose exact
    characteristic is not formed (``2 n > MAX_EXACT_DEGREE``), whatever its channels."""
    from .characteristic import exact_characteristic_allowed

    active = active_channels(plant)
    if not exact_characteristic_allowed(plant):
        return "spectral"
    if len(active) <= 1:
        return "one delay"
    if len({c.delay for c in active}) == 1:
        return "equal delays"
    return "several delays"


@dataclass(frozen=True)
class StabilityAnalysis:
    """The verdict on a plant's delayed loop at its channels' gains and delays, and how it was reached.

    Attributes
    ----------
    plant : Plant
    method : str
        One of :data:`METHODS`.
    exact : DelaySwitchAnalysis, EqualDelayAnalysis or None
        The exact analysis (one delay, or one common delay): crossing frequencies with their
        directions, critical delays, stable delay intervals, Theorem 1's classification. Its
        attributes are the record's too (``analysis.classification``,
        ``analysis.is_stable(tau)``).
    spectrum : SpectrumResult
        Rightmost roots (collocation and Newton) at the channels' delays.
    argument : ArgumentCount
        Roots with ``Re s > 0`` by the argument principle.
    margins : StabilityMargins or None
        Two-sided delay and gain margins, where asked for (``margins=True``).
    """

    plant: object = field(repr=False)
    method: str
    exact: object = field(repr=False)
    spectrum: object = field(repr=False)
    argument: ArgumentCount
    margins: object = field(default=None, repr=False)

    def __post_init__(self) -> None:
        # the one-delay analysis reports the record's spectral check (also after a replace)
        exact = self.exact
        if self.method == "one delay" and exact is not None and exact.spectrum is not self.spectrum:
            from dataclasses import replace

            object.__setattr__(self, "exact", replace(exact, spectrum=self.spectrum))

    def __getattr__(self, name: str):
        # the exact analysis's own results (Theorem 1's classification, the sign list of F,
        # is_stable(tau), ...) are the record's too
        exact = self.__dict__.get("exact")
        if name.startswith("_") or exact is None:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        try:
            return getattr(exact, name)
        except AttributeError:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}") from None

    @property
    def deciding_channel(self):
        """The active channel (one delay), or the first channel if none is active."""
        return _deciding_channel(self.plant)

    @property
    def delay(self) -> float | None:
        """The common delay of the active channels, s (None if they differ)."""
        delays = {c.delay for c in active_channels(self.plant)} or {self.plant.channels[0].delay}
        return delays.pop() if len(delays) == 1 else None

    @property
    def unstable_roots(self) -> int | None:
        """Roots with Re s > 0 by the deciding method (None: undecided)."""
        if self.exact is not None and not getattr(self.exact, "degenerate", False):
            return int(self.exact.unstable_root_count(self.delay))
        if self.argument.count is not None and self.argument.count == self.spectrum.unstable_count:
            return self.argument.count
        return None

    @property
    def stable(self) -> bool:
        """Asymptotically stable: no root with Re s >= 0 (by the deciding method)."""
        if self.exact is not None and not getattr(self.exact, "degenerate", False):
            return bool(self.exact.is_stable(self.delay))
        return (self.argument.count == 0 and self.spectrum.unstable_count == 0 and self.spectrum.abscissa < 0
                and not self.argument.on_axis)

    @property
    def verdict(self) -> str:
        """One of :data:`VERDICTS`."""
        if self.stable:
            return "stable"
        return "unstable" if self.unstable_roots else "not asymptotically stable"

    @property
    def rightmost_roots(self) -> np.ndarray:
        """The rightmost characteristic roots found (Im >= 0, rightmost first), 1/s."""
        return self.spectrum.roots

    @property
    def rightmost_root(self) -> complex:
        """The rightmost root found, 1/s."""
        return complex(self.spectrum.rightmost)

    @property
    def spectral_abscissa(self) -> float:
        """Largest real part of the roots found, 1/s."""
        return float(self.spectrum.abscissa)

    @property
    def crossings(self) -> tuple:
        """Crossing frequencies of the imaginary axis with their directions (exact methods; () otherwise)."""
        return () if self.exact is None else tuple(self.exact.crossings)

    @property
    def classification(self) -> str | None:
        """Theorem 1's class along the delay axis (exact methods; None otherwise)."""
        return None if self.exact is None else self.exact.classification

    @property
    def stable_delay_intervals(self) -> tuple | None:
        """Delays (s) with every root in ``Re s < 0`` (exact methods; None otherwise)."""
        return None if self.exact is None else self.exact.stable_delay_intervals

    @property
    def agree(self) -> bool:
        """Spectral count, argument-principle count and (where there is one) exact count agree."""
        counts = {self.spectrum.unstable_count, self.argument.count}
        if self.exact is not None:
            counts.add(int(self.exact.unstable_root_count(self.delay)))
        return len(counts) == 1

    @property
    def note(self) -> str:
        if self.agree:
            return ""
        parts = [f"spectral method {self.spectrum.unstable_count}",
                 f"argument principle {'undecided (a root on the axis)' if self.argument.count is None else self.argument.count}"]
        if self.exact is not None:
            parts.insert(0, f"exact analysis {int(self.exact.unstable_root_count(self.delay))}")
        decided = ("the exact analysis decides the verdict" if self.exact is not None
                   else "the verdict is 'not stable' unless both find no unstable root")
        return "the methods disagree on the number of roots with Re s > 0 (" + ", ".join(parts) + f"); {decided}"

    def to_dict(self) -> dict[str, object]:
        """JSON-ready; the one-delay analysis's keys at the top level, margins only if computed."""
        spec = self.spectrum
        out: dict[str, object] = {}
        if self.method == "one delay":
            out.update(self.exact.to_dict())
        elif self.exact is not None:
            out["exact"] = self.exact.to_dict()
            out["stable_delay_intervals_s"] = out["exact"]["stable_delay_intervals_s"]
            out["classification"] = self.exact.classification
        out.update({
            "method": self.method,
            "method_description": METHODS[self.method],
            "channels": [{"name": c.name, "gain": c.gain, "delay_s": c.delay, "gain_unit": c.gain_unit,
                          "actuator": c.actuator, "sensor": str(c.sensor)} for c in self.plant.channels],
            "verdict": self.verdict,
            "stable_at_tau": self.stable,
            "unstable_roots_at_tau": self.unstable_roots,
            "rightmost_root": complex(spec.rightmost),
            "rightmost_root_residual": float(spec.residuals[0]),
            "roots": [complex(r) for r in spec.roots],
            "residuals": [float(r) for r in spec.residuals],
            "spectral_unstable_roots_at_tau": spec.unstable_count,
            "spectral_discretisation": spec.discretisation,
            "spectral_converged": spec.converged,
            "argument_principle": self.argument.to_dict(),
            "methods_agree": self.agree,
            "methods_note": self.note,
        })
        if self.delay is not None:
            out["tau_s"] = self.delay
        if self.method == "one delay":
            out["spectral_agrees"] = self.exact.spectral_agrees
            out["spectral_note"] = self.exact.spectral_note
        out["model"] = self.plant.name
        if self.margins is None:
            out.update({"delay_margin": None, "gain_margin": None, "margins_computed": False})
        else:
            out.update({**self.margins.to_dict(), "margins_computed": True})
        return out

    def summary(self) -> str:
        lines = [f"{self.plant.name}: {len(active_channels(self.plant))} active delayed channel(s); "
                 f"method: {METHODS[self.method]}"]
        for c in self.plant.channels:
            lines.append(f"  channel {c.name}: g = {c.gain:g} {c.gain_unit}, tau = {c.delay:g} s")
        if self.method == "one delay":
            lines.append(self.exact.summary())
        elif self.exact is not None:
            e = self.exact
            lines.append(f"  exact (one common delay): {e.classification}; stable at zero delay: "
                         f"{'yes' if e.stable_at_zero_delay else 'no'}")
            for c in e.crossings:
                word = {1: "destabilising", -1: "stabilising", 0: "undecided"}[c.direction]
                delays = c.critical_delays(min(e.switch_horizon, 100.0))[:4]
                lines.append(f"  crossing omega = {c.omega:.8g} rad/s ({word}): tau = "
                             + (", ".join(f"{t:.6g}" for t in delays) or "none") + " s")
            intervals = ", ".join(f"[{lo:.6g}, {'inf' if hi is None else f'{hi:.6g}'})"
                                  for lo, hi in e.stable_delay_intervals) or "none"
            lines.append(f"  stable common-delay intervals: {intervals}")
        r = self.spectrum.rightmost
        n = self.unstable_roots
        verdict = "stable" if self.stable else (f"unstable ({n} root(s) with Re s > 0)" if n else
                                                "not asymptotically stable")
        lines.append(f"  verdict: {verdict}; rightmost root {r.real:.8g} {'+' if r.imag >= 0 else '-'} "
                     f"{abs(r.imag):.8g}i (residual {self.spectrum.residuals[0]:.1e}, N = "
                     f"{self.spectrum.discretisation}); argument principle: "
                     f"{'undecided' if self.argument.count is None else self.argument.count} root(s) with Re s > 0")
        if self.note:
            lines.append(f"  warning: {self.note}")
        lines.append(self.margins.summary() if self.margins is not None
                     else "  margins: not computed (add --margins)")
        return "\n".join(lines)


def _deciding_channel(plant):
    active = active_channels(plant)
    return active[0] if active else plant.channels[0]


def analyze_stability(plant, *, tau_max: float | None = None, state_gain=None,
                      margins: bool = False) -> StabilityAnalysis:
    """The stability of a plant's delayed loop at its channels' gains and delays.

    Parameters
    ----------
    plant : Plant or an adapter carrying one (the paper's ``VehicleModel``)
        With its delayed channels' gains (N/m, N s/m for velocity sensors) and delays (s).
    tau_max : float, optional
        One active channel: list critical delays up to this delay, s.
    state_gain : array_like, shape (n_actuators, 2 n_dof), optional
        ``K_x`` of an instantaneous state feedback ``f = K_x X`` added to the loop
        (:func:`.state_feedback.fold_state_feedback`; default none).
    margins : bool
        Also compute the two-sided delay and gain margins (:func:`stability_margins`).

    Returns
    -------
    StabilityAnalysis

    Raises
    ------
    ParameterError
        For something that is not a plant, a plant without a delayed channel, or a
        `tau_max` where no single delay is analysed.

    Examples
    --------
    The paper's harmonic optimum is delay-independent stable:

    >>> from tdsuspension import VehicleModel
    >>> r = analyze_stability(VehicleModel().with_feedback(g=18815.1535, tau=0.868044))
    >>> r.verdict, r.method, r.classification, r.real_roots_of_F
    ('stable', 'one delay', 'delay-independent stable', 0)
    """
    from dataclasses import replace

    from .characteristic import plant_quasi_polynomial
    from .switching import analyze_quasi_polynomial

    try:
        plant = as_plant(plant)
    except ParameterError:
        raise ParameterError(f"plant = {plant!r} is not allowed: must be a Plant (tdsuspension.models.load_model(NAME) "
                             "or a model file) or an adapter carrying one (the paper's VehicleModel)",
                             parameter="plant", value=plant) from None
    if not plant.channels:
        raise ParameterError(f"model {plant.name!r} is not allowed: it has no delayed feedback channel")
    if not isinstance(margins, bool):
        raise ParameterError(f"margins = {margins!r} is not allowed: must be True or False", parameter="margins")
    if state_gain is not None:
        from .state_feedback import check_state_gain, fold_state_feedback

        if np.any(check_state_gain(plant, state_gain)):
            plant = fold_state_feedback(plant, state_gain)
    method = stability_method(plant)
    argument = argument_principle_count(plant)
    if method == "one delay":
        from .spectrum import one_channel_delay_system, rightmost_roots

        channel = _deciding_channel(plant)
        exact = analyze_quasi_polynomial(plant_quasi_polynomial(plant, channel=channel.name), tau_max=tau_max)
        spectrum = rightmost_roots(one_channel_delay_system(plant), bands=exact.gain_above_one)
        exact = replace(exact, tau=channel.delay, spectrum=spectrum)
        result = StabilityAnalysis(plant=plant, method=method, exact=exact, spectrum=spectrum, argument=argument)
    else:
        if tau_max is not None:
            if method == "spectral":
                raise ParameterError(f"tau_max = {tau_max!r} is not allowed for model {plant.name!r} with "
                                     f"{plant.n_dof} degrees of freedom: it bounds the critical delays of the exact "
                                     "one-delay analysis, which is not formed above MAX_EXACT_DEGREE")
            raise ParameterError(f"tau_max = {tau_max!r} is not allowed with {len(active_channels(plant))} active "
                                 "channels: it bounds the critical delays of one delayed channel")
        exact = None
        if method == "equal delays":
            from .equal_delays import analyze_equal_delays

            exact = analyze_equal_delays(plant)
        spectrum = channel_roots(channel_system(plant))
        result = StabilityAnalysis(plant=plant, method=method, exact=exact, spectrum=spectrum, argument=argument)
    if margins:
        result = replace(result, margins=stability_margins(plant, stable=result.stable))
    return result


def stability_margins(plant, *, stable: bool | None = None) -> StabilityMargins:
    """Common and per-channel delay and gain margins of a stable loop (None if unstable).

    Parameters
    ----------
    plant : Plant
    stable : bool, optional
        The verdict on the loop if already known (default: :func:`~tdsuspension.stability.analyze_stability`).
    """
    if stable is None:
        stable = analyze_stability(plant).stable
    if not stable:
        return StabilityMargins(None, None, {}, {})
    from .margins import delay_margin, gain_margin

    system = channel_system(plant)
    active = [n for n, g in zip(system.names, system.gains) if g != 0]
    if not active:
        return StabilityMargins(Margin("delay", "all", 0.0, None, True, "no active channel"),
                                Margin("gain", "all", None, None, True, "no active channel"), {}, {})
    several = len(active) > 1
    return StabilityMargins(
        delay=delay_margin(plant), gain=gain_margin(plant),
        delay_per_channel={n: delay_margin(plant, channel=n) for n in active} if several else {},
        gain_per_channel={n: gain_margin(plant, channel=n) for n in active} if several else {})
