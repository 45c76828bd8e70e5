"""Optimisation of the delayed-feedback parameters (the paper's Section 4)."""

from .pso import (
    AdaptiveInertia,
    ConstantInertia,
    LinearDecreasingInertia,
    PSOResult,
    particle_swarm,
)

__all__ = [
    "particle_swarm",
    "PSOResult",
    "AdaptiveInertia",
    "ConstantInertia",
    "LinearDecreasingInertia",
]
