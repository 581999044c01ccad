"""What the commands share: option types, the common options, fresh seeds, the frame, the exit codes and the
check of a drive's configuration.

Light on purpose: the standard library only at import (see :mod:`episodic_air.commands`).
"""

from __future__ import annotations

import argparse
import os
import shlex
from collections.abc import Sequence
from typing import TYPE_CHECKING

from episodic_air.arg_types import nonneg_int, positive_int

if TYPE_CHECKING:  # pragma: no cover
    from episodic_air.config import AIRConfig

__all__ = ["EXIT_CODES", "FRAME", "PEER_NAMES", "PRESET_NAMES", "ROUTE_OPTIONS", "SHIPPED_MAPS", "add_config",
           "add_gif", "add_log_arguments", "add_route_options", "add_seed", "check_drive_config", "command_line",
           "fresh_seed", "nonneg_int", "positive_int", "room", "seed_of"]

ROUTE_OPTIONS = (("--route", "route"), ("--map", "map"), ("--from", "from_room"), ("--to", "to_room"),
                 ("--start", "start"), ("--config", "config"))
"""The options of :func:`add_route_options` (flag, attribute), as :func:`command_line` writes them."""

PRESET_NAMES = ("paper", "default", "salient")
"""The presets of :data:`episodic_air.config.PRESETS` (a test holds the two equal)."""
SHIPPED_MAPS = ("office", "tiny", "two_halls")
"""The maps of :data:`episodic_air.world.maps.MAPS` (a test holds the two equal)."""
PEER_NAMES = ("pfoe", "pfoe-1pct", "pfoe-advance", "pfoe-mode", "pfoe-replay", "bc-gbt", "bc-history",
              "bc-knn-memoryless", "bc-mlp-1s")
"""The peers of :data:`episodic_air.peers.PEERS`, in its order (a test holds the two equal): named here so that
neither ``--help`` nor a refused name loads them (scikit-learn)."""

FRAME = ("Poses are in the map's frame: x and y in metres, x to the east (right on the map's drawing), "
         "y to the north (up), yaw in degrees counter-clockwise from east; 'episodic-air map MAP' prints "
         "every room, door and hallway with its coordinates.")
EXIT_CODES = ("Exit status: 0 done (every drive reached its goal), 1 done but a drive did not reach its goal, or "
              "an internal error (a bug: one line on stderr; --traceback shows where), 2 refused (bad input: one "
              "line on stderr, no file or folder created or changed).")


def room(text: str) -> int:
    """An argparse type: a room number."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a room number (an integer), got {text!r}") from None


def add_config(p: argparse.ArgumentParser, what: str = "AIR's configuration") -> None:
    """``--config``: a preset or a TOML file."""
    p.add_argument("--config", default=None, metavar="PRESET|FILE.toml",
                   help=f"{what}: a preset, 'paper' (the text as written), 'default' (the default: the paper with "
                        "our departures where it is fragile) or 'salient' (events where the side sonars change, "
                        "measured and not adopted), or an AIR config TOML file")


def add_seed(p: argparse.ArgumentParser, what: str) -> None:
    """``--seed``: default a fresh seed, drawn, printed and stored with the episode."""
    p.add_argument("--seed", type=nonneg_int, default=None, metavar="S",
                   help=f"seed of {what} (default: a fresh one, printed and stored with the episode; "
                        "give it again to reproduce the run exactly)")


def add_gif(p: argparse.ArgumentParser) -> None:
    """``--gif`` / ``--no-gif``: the animated GIF of AIR's run (default: none; writing it takes seconds)."""
    p.add_argument("--gif", action=argparse.BooleanOptionalAction, default=False,
                   help="also write run.gif, the run animated (default: no GIF)")


def fresh_seed() -> int:
    """A new run seed from the operating system's entropy (0 .. 999999, short enough to type)."""
    return int.from_bytes(os.urandom(4), "big") % 1_000_000


def command_line(command: str, seed: int, args: argparse.Namespace, options: Sequence[tuple[str, str]]) -> str:
    """``COMMAND --seed SEED`` and each of ``options`` (flag, attribute of ``args``) that is set, quoted for a
    shell: the command line that drives the run again (stored with its episodes, shown by ``inspect``)."""
    parts = [command, "--seed", str(seed)]
    for flag, attr in options:
        value = getattr(args, attr, None)
        if value is not None:
            parts += [flag, shlex.quote(str(value))]
    return " ".join(parts)


def seed_of(args: argparse.Namespace) -> int:
    """``--seed``, or a fresh seed (:func:`fresh_seed`)."""
    return fresh_seed() if args.seed is None else int(args.seed)


def add_route_options(p: argparse.ArgumentParser, *, start: bool = False) -> None:
    """``--route`` or ``--map/--from/--to`` (and, for ``run``, ``--start``), then ``--config``."""
    p.add_argument("--route", default=None, metavar="ROUTE",
                   help="a shipped route name or a route TOML file (default room8_to_room2)")
    p.add_argument("--map", default=None, metavar="MAP",
                   help=f"with --from/--to: a shipped map ({', '.join(SHIPPED_MAPS)}) or a map TOML file "
                        "(default office); the route is planned from the map's hallways")
    p.add_argument("--from", dest="from_room", type=room, default=None, metavar="A",
                   help="the start room (see 'episodic-air map MAP' for the rooms)")
    p.add_argument("--to", dest="to_room", type=room, default=None, metavar="B", help="the goal room")
    if start:
        p.add_argument("--start", default=None, metavar="X,Y,YAW_DEG",
                       help="start at this pose (m, m, degrees in the map's frame) instead of in the start room")
    add_config(p)


def add_log_arguments(p: argparse.ArgumentParser) -> None:
    """The options that name one robot log (``import`` and ``replay``): ``--bag | --csv``, ``--topics``,
    ``--behavior-column``."""
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--bag", help="a rosbag2 folder (MCAP or sqlite3)")
    src.add_argument("--csv", help="a CSV log: a header, one row per tick")
    p.add_argument("--topics", default=None, help="TOML naming the log's topics, sensor ranges, labels")
    p.add_argument("--behavior-column", default="behavior", help="the CSV column of behavior labels")


def check_drive_config(config: AIRConfig, specs: Sequence[str] = (), source: str | None = None) -> None:
    """Refuse, before any file is touched, a configuration that AIR's agent on the Pioneer cannot be built with:
    :func:`~episodic_air.agent_config.check_agent_config` (``sampling.sensor_max``,
    ``selection.fallback_behavior`` for a memory of behaviors ``specs``), then the sizes the episodic
    subsystem checks when it is built (``sampling.sensors`` and ``likelihood.sigma`` against the 32
    readings). Every problem is a one-line :class:`~episodic_air.config.ConfigError` naming ``source``
    (the ``--config`` file) when given. Loads numpy, not the episodic subsystem (numba)."""
    from episodic_air.agent_config import air_config_for_pioneer, check_agent_config
    from episodic_air.config import ConfigError
    from episodic_air.episodic.likelihood import sigma_vector
    from episodic_air.episodic.sampling import EventSampler
    from episodic_air.robot import OBS_DIM

    check_agent_config(config, specs, source)
    pioneer = air_config_for_pioneer(config)
    try:
        EventSampler(pioneer.sampling, OBS_DIM)
        sigma_vector(pioneer.likelihood.sigma, OBS_DIM)
    except ValueError as exc:
        raise ConfigError(f"{source}: {exc}" if source else str(exc)) from None
