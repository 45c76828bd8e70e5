"""Stationary RMS of a plant's outputs on a road with a continuous spectrum.

The road's one-sided displacement PSD is ``G(f) = level f^-w`` (m^2/Hz) on a band
(:class:`RoadSpectrum`; ISO 8608 gives ``w = 2``, white road velocity). An output with
transfer function ``H`` (per unit road displacement) has the variance
``int |H(2 pi f)|^2 G(f) df``. Two methods (``docs/stationary.md``):

- ``"lyapunov"`` (white road velocity on the whole axis, delay-free loop, every contact at
  one position, no channel measuring an absolute displacement): the loop in coordinates relative to the road, driven by the white road
  velocity, solves ``A P + P A^T + q B_w B_w^T = 0`` exactly;
- ``"quadrature"`` (any loop, with delays and wheelbase delays): adaptive Gauss-Kronrod
  quadrature of ``|H|^2 G`` with breakpoints at the natural frequencies;
- ``"panels"`` (any loop, and batches of gains and delays through
  :func:`stationary_rms` with ``gains`` and ``delays``): fixed Gauss-Legendre panels split at the natural
  frequencies (the tail above the last one mapped onto a finite interval), refined until
  the result settles.

An output whose response to a static road offset is not zero (an absolute displacement)
has an unbounded variance under white road velocity: it is reported as ``inf``.
"""

from .moments import (
    EULER_GAMMA,
    SpectralMoments,
    exceedance_level,
    exceedance_probability,
    expected_peak,
    line_spectral_moments,
    spectral_moments,
    spectral_moments_batch,
    upcrossing_rate,
)
from .rms import (
    METHODS,
    PANEL_NODES,
    PANEL_REFINEMENTS,
    ROUNDOFF_FLOOR,
    StationaryBatch,
    StationaryResponse,
    _panel_nodes,
    _settle_change,
    stationary_rms,
    stationary_rms_batch,
)
from .road_spectrum import RoadSpectrum, as_spectrum

__all__ = ["RoadSpectrum", "StationaryResponse", "StationaryBatch", "stationary_rms",
           "METHODS", "SpectralMoments", "spectral_moments", "spectral_moments_batch", "line_spectral_moments",
           "upcrossing_rate", "exceedance_probability", "exceedance_level", "expected_peak", "as_spectrum"]
