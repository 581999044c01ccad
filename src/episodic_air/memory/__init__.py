"""The memory layer: events and episodes (Eq 1-5) and the episodic memory store (columnar + SQLite)."""

from episodic_air.memory.episode import Episode
from episodic_air.memory.errors import MemoryFileError, MemoryFormatError
from episodic_air.memory.event import Event
from episodic_air.memory.sqlite_store import inspect_memory
from episodic_air.memory.store import EpisodicMemory

__all__ = ["Episode", "EpisodicMemory", "Event", "MemoryFileError", "MemoryFormatError", "inspect_memory"]
