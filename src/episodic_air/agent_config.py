"""What AIR's agent makes of a configuration on the Pioneer, and of a memory's behaviors.

:func:`air_config_for_pioneer` fills in what the robot decides (``sampling.sensor_max``),
:func:`with_fallback_behavior` the behavior AIR falls back to (``selection.fallback_behavior``),
:func:`behavior_table` numbers the library's behaviors as a memory does. :class:`~episodic_air.agent.AIRAgent`
builds itself with them; :func:`check_agent_config` runs them ahead of it, so that a command refuses a
configuration the Pioneer cannot take before any file is touched. Light on purpose (no simulator, no
numba): a refusal loads none of the agent.
"""

from __future__ import annotations

from collections.abc import Sequence

from episodic_air.behavior.subsystem import Behavior, BehaviorLibrary, default_library
from episodic_air.config import AIRConfig, ConfigError, default_config
from episodic_air.memory import EpisodicMemory
from episodic_air.robot import OBS_DIM, READING_FULL_SCALE

__all__ = ["air_config_for_pioneer", "behavior_table", "check_agent_config", "with_fallback_behavior"]


def air_config_for_pioneer(base: AIRConfig | None = None) -> AIRConfig:
    """``base`` (default: :func:`default_config`) with what the Pioneer decides filled in where it is unset.

    ``sampling.sensor_max`` unset: the Pioneer's full scale (sonar 5 m, bumpers 1,
    :data:`~episodic_air.robot.READING_FULL_SCALE`); set, it must have 1 or 32 values (else
    :class:`ConfigError`). Every other field is kept as given.
    """
    cfg = base or default_config()
    given = cfg.sampling.sensor_max
    if not given:
        return cfg.with_(sampling__sensor_max=READING_FULL_SCALE)
    if len(given) not in (1, OBS_DIM):
        raise ConfigError(
            f"config key 'sampling.sensor_max': expected 1 or {OBS_DIM} values for the Pioneer's {OBS_DIM} "
            f"readings (or none: derived from the robot), got {len(given)}"
        )
    return cfg


def with_fallback_behavior(config: AIRConfig, ids: dict[str, int], fallback: str) -> AIRConfig:
    """``selection.fallback_behavior`` filled in with the id of ``fallback`` if unset; a set id must be
    one of ``ids`` (the agent's behaviors, name -> id), else :class:`ConfigError`."""
    given = config.selection.fallback_behavior
    if given is None:
        return config.with_(selection__fallback_behavior=ids[fallback])
    if given not in ids.values():
        known = ", ".join(f"{i} ({n})" for n, i in sorted(ids.items(), key=lambda kv: kv[1]))
        raise ConfigError(
            f"config key 'selection.fallback_behavior': expected the id of one of the agent's behaviors "
            f"({known}), got {given}"
        )
    return config


def behavior_table(memory: EpisodicMemory, library: BehaviorLibrary) -> tuple[dict[str, int], dict[int, Behavior]]:
    """Behavior name -> the memory's id of its schema set, and id -> a behavior with that set.

    Ids are the memory's (registered in library order when new); two behaviors with the same
    schema set (``exit_room`` and ``enter_room``) share one id, driven by the first of them.
    """
    ids = {b.name: memory.behavior_id(b.spec) for b in library}
    by_id: dict[int, Behavior] = {}
    for b in library:
        by_id.setdefault(ids[b.name], b)
    return ids, by_id


def check_agent_config(config: AIRConfig, specs: Sequence[str] = (), source: str | None = None) -> None:
    """Refuse a configuration the Pioneer cannot take (``sampling.sensor_max``, ``selection.fallback_behavior``
    for a memory whose behaviors are ``specs``), as :class:`~episodic_air.agent.AIRAgent` would, before any
    file is touched; the one-line :class:`ConfigError` names ``source`` (the ``--config`` file) when given."""
    ram = EpisodicMemory(OBS_DIM)
    for spec in specs:
        ram.behavior_id(spec)
    ids, _ = behavior_table(ram, default_library())
    try:
        with_fallback_behavior(air_config_for_pioneer(config), ids, "wander")
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}" if source else str(exc)) from None
