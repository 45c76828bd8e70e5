"""The road options ``simulate`` and ``compare`` share: ``--road`` and its parameters, parsed
and checked once (:func:`tdsuspension.scenarios.road_from_options`)."""

from __future__ import annotations

import argparse

from ..road import ISO8608_CLASSES
from ..scenarios import ROAD_KINDS, ROAD_OPTIONS, RoadChoice, road_from_options

__all__ = ["add_road_options", "road_choice", "option_name", "ROAD_KINDS"]


def option_name(key: str) -> str:
    """How a road option is typed: ``road_class`` -> ``--road-class``."""
    return "--" + key.replace("_", "-")


def add_road_options(parser: argparse.ArgumentParser, *, road_help: str = "road input",
                     model_note: str = "with --model one profile drives every track") -> None:
    """``--road`` (required, one of :data:`~tdsuspension.scenarios.ROAD_KINDS`) and the options
    of each kind, in a group ``road``."""
    road = parser.add_argument_group("road")
    road.add_argument("--road", required=True, choices=ROAD_KINDS, help=road_help)
    road.add_argument("--amplitude", type=float, metavar="M",
                      help="harmonic: amplitude, m (default 0.05)")
    road.add_argument("--omega", type=float, metavar="W",
                      help="harmonic: angular frequency, rad/s (default 6.6)")
    road.add_argument("--road-class", choices=("paper",) + tuple(ISO8608_CLASSES),
                      help="random: ISO 8608 class, or 'paper' for the paper's Table 4 road "
                           "(default paper)")
    road.add_argument("--speed", type=float, metavar="V",
                      help="random (ISO class): vehicle speed, m/s (default 20); bump: speed "
                           "over the bump (default 10); file: speed for a distance profile")
    road.add_argument("--band", type=float, nargs=2, metavar=("F1", "F2"),
                      help="random: temporal band, Hz (default 1 8 for paper, 0.5 30 for ISO)")
    road.add_argument("--intervals", type=int, metavar="N",
                      help="random: number of sines (default 200 for paper, 300 for ISO)")
    road.add_argument("--seed", type=int, metavar="S", help="random: seed of the phases (default 2021)")
    road.add_argument("--height", type=float, metavar="M",
                      help="bump: height, m; negative for a pothole (default 0.05)")
    road.add_argument("--length", type=float, metavar="M", help="bump: length, m (default 2)")
    road.add_argument("--start", type=float, metavar="S", help="bump: arrival time, s (default 0.5)")
    road.add_argument("--file", metavar="CSV",
                      help="file: profile with columns time (s) or distance (m, with --speed), "
                           "displacement (m); the vehicle starts at rest in static equilibrium on "
                           f"its first sample (t = 0 there); {model_note}")


def road_choice(args: argparse.Namespace) -> RoadChoice:
    """The road of the options, with its run's defaults; a refusal names the option as typed."""
    return road_from_options(args.road, names=option_name, **{k: getattr(args, k) for k in ROAD_OPTIONS})
