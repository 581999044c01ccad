"""episodic-air: AIR, episodic-memory-based anticipatory robot control (Endo & Arkin, ICRA 2008).

Importing the package loads nothing but this file: the names below come from
:mod:`episodic_air.config` on first use (PEP 562), so that ``episodic-air --help`` starts at once.
It loads neither Gymnasium nor MuJoCo: the episodic subsystem, the memory and the configuration
stand alone. ``import episodic_air.envs`` registers the Gymnasium id ``episodic_air/Office-v0`` (or
name the module in the id: ``gym.make("episodic_air.envs:episodic_air/Office-v0")``).
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["AIRConfig", "ConfigError", "__version__", "load_config", "paper_config", "save_config"]

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (start-up time)
if TYPE_CHECKING:
    from typing import Any

    from episodic_air.config import AIRConfig, ConfigError, load_config, paper_config, save_config


def __getattr__(name: str) -> Any:
    """The configuration's names, imported on first use (start-up time)."""
    if name in __all__ and name != "__version__":
        import episodic_air.config as config  # here, not at the top: the CLI's start-up needs no config

        return getattr(config, name)
    raise AttributeError(f"module 'episodic_air' has no attribute {name!r}")
