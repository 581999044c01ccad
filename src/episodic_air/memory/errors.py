"""The two error types of the memory layer.

Both subclass :class:`~episodic_air.errors.EpisodicAirError` (a :class:`ValueError`), so a caller that
only wants "bad input" can catch that; each message is one line that names what is wrong (the field,
or the file) and, where it applies, what was expected and what was found.
"""

from __future__ import annotations

from episodic_air.errors import EpisodicAirError, one_line

__all__ = ["MemoryFileError", "MemoryFormatError"]


class MemoryFormatError(EpisodicAirError):
    """An :class:`~episodic_air.memory.event.Event` or
    :class:`~episodic_air.memory.episode.Episode` is malformed (Eq 1-5).

    The message names the field and the expected vs. actual value, e.g.
    ``"Event.observation: expected finite values, got nan at index 3"``.
    """


class MemoryFileError(EpisodicAirError):
    """A memory file cannot be opened, read or written.

    The message is one line naming the path and the problem, e.g.
    ``"/tmp/m.air: not an episodic-air memory (SQLite application_id 0, expected 0x41495231)"``.
    A file that raised this on open was not modified.
    """

    def __init__(self, message: str) -> None:
        # SQLite's own messages can span lines (e.g. a malformed schema quotes its CREATE TABLE) or
        # quote bytes of a corrupt file that str.splitlines counts as line breaks (\x1d, \x85, ...).
        text = one_line(message)
        super().__init__("".join(c if c.isprintable() else repr(c)[1:-1] for c in text))
