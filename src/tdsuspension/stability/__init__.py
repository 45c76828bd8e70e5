"""Delay-dependent stability of the delayed loop (the paper's Section 3), two ways.

- :mod:`.characteristic`: the exact quasi-polynomial ``P(s) + Q(s) e^{-s tau}``;
- :mod:`.switching`: the analytic path -- F(omega), sign lists and Sturm counts,
  crossing frequencies, critical delays, stable delay intervals, Theorem 1;
- :mod:`.gain_engine`: the same theory for whole swarms of (g, tau) (the screen's and the
  charts' engine; the paper's feasibility test :func:`stable_mask`);
- :mod:`.spectrum`: the numerical path -- rightmost roots by spectral collocation of
  the infinitesimal generator, refined by Newton;
- :mod:`.closed_loop`: which test decides a linear loop (exact for the delayed channel,
  eigenvalues for undelayed state feedback), per particle (:func:`loop_stability`);
- :mod:`.delays`: several delayed channels -- collocation with Newton, and the
  argument-principle count;
- :mod:`.equal_delays`: the exact crossing analysis when the channels share one delay;
- :mod:`.analysis`: the one entry point, :func:`analyze_stability` (any plant, or the paper's
  ``VehicleModel``): verdict, method, rightmost roots, crossings and stable delay intervals
  where an exact method applies, margins on request, in one :class:`StabilityAnalysis`;
- :mod:`.channels`: the one float characteristic matrix ``Z(s)`` of a plant's loop;
- :mod:`.screen`: one stability screen for batches of loops of any plants
  (:func:`screen_loops`: eigenvalues, the vectorised exact one-delay test, the exact
  common-delay analysis, the spectral and argument-principle check), with an
  instantaneous state feedback folded into the loop by :mod:`.state_feedback`;
- :mod:`.margins`: two-sided delay and gain margins;
- :mod:`.torus`: delay independence of one or two channels, decided exactly;
- :mod:`.channel_chart`: charts over any two channel parameters;
- :mod:`.charts`: the (g, tau) chart of any one-channel or equal-delay loop.

The paper's (g1, zeta2) map (its Figure 3) lives in :mod:`tdsuspension.paper.charts`; its
old names here are deprecated aliases.
"""

from .characteristic import (
    CharacteristicQuasiPolynomial,
    FeedbackCharacteristic,
    characteristic_quasi_polynomial,
    feedback_characteristic,
    symbolic_characteristic,
)
from .closed_loop import LoopStability, eigenvalue_stability, loop_stability
from .channel_chart import ChannelChart, channel_chart
from .delays import (
    ArgumentCount,
    ChannelSystem,
    StateDelaySystem,
    argument_principle_count,
    channel_roots,
    channel_system,
)
from .equal_delays import EqualDelayAnalysis, analyze_equal_delays
from .margins import Margin, StabilityMargins, delay_margin, gain_margin
from .analysis import VERDICTS, StabilityAnalysis, analyze_stability, stability_margins
from .._characteristic import characteristic_matrix
from .plant_stability import analyze_plant_stability
from .screen import SCREEN_METHODS, LoopScreen, LoopVerdict, ScreenCache, screen_loops
from .spectrum import DelaySystem, SpectrumResult, generator_matrix, rightmost_roots
from .torus import TorusTest, torus_test
from .switching import (
    CLASSIFICATIONS,
    Crossing,
    DelaySwitchAnalysis,
    analyze_quasi_polynomial,
    discriminant_sequence,
    f_polynomial,
    revised_sign_list,
    sign_list,
    sign_list_root_counts,
    sturm_real_root_count,
)
from .gain_engine import stable_mask, unstable_root_count

__all__ = [
    "CharacteristicQuasiPolynomial",
    "FeedbackCharacteristic",
    "characteristic_quasi_polynomial",
    "feedback_characteristic",
    "symbolic_characteristic",
    "f_polynomial",
    "discriminant_sequence",
    "sign_list",
    "revised_sign_list",
    "sign_list_root_counts",
    "sturm_real_root_count",
    "Crossing",
    "StabilityAnalysis",
    "DelaySwitchAnalysis",
    "VERDICTS",
    "characteristic_matrix",
    "CLASSIFICATIONS",
    "analyze_quasi_polynomial",
    "analyze_stability",
    "unstable_root_count",
    "stable_mask",
    "DelaySystem",
    "SpectrumResult",
    "generator_matrix",
    "rightmost_roots",
    "LoopStability",
    "loop_stability",
    "eigenvalue_stability",
    "ChannelSystem",
    "StateDelaySystem",
    "ArgumentCount",
    "channel_system",
    "channel_roots",
    "argument_principle_count",
    "EqualDelayAnalysis",
    "analyze_equal_delays",
    "Margin",
    "StabilityMargins",
    "delay_margin",
    "gain_margin",
    "stability_margins",
    "TorusTest",
    "torus_test",
    "ChannelChart",
    "channel_chart",
    "SCREEN_METHODS",
    "LoopVerdict",
    "LoopScreen",
    "ScreenCache",
    "screen_loops",
]

from .._deprecation import module_getattr  # noqa: E402

#: Old names kept for one release: each use warns and names the new home (nothing here
#: imports the paper's package; the paper's charts import this one).
__getattr__ = module_getattr(__name__, {
    **{name: f"tdsuspension.paper.charts:{name}" for name in (
        "DampingGainMap", "ClassBoundaries", "MAP_CLASSES", "map_class", "class_boundaries", "damping_gain_map",
        "PAPER_OPTIMA")},
    "GainDelayChart": "tdsuspension.stability.charts:GainDelayChart",
    "gain_delay_chart": "tdsuspension.paper.charts:gain_delay_chart",
    "PlantStability": "tdsuspension.stability.analysis:StabilityAnalysis",
})


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
