"""The project's error types: what episodic-air refuses, told apart from a bug.

Every error the project raises on purpose for bad input (a file, field, row, option or name it
cannot take) is an :class:`EpisodicAirError`; its message is one line that names what is wrong and,
where it applies, what was expected and what was found. The command line prints such an error as
``episodic-air: error: MESSAGE`` and exits with status 2; any other exception is a bug (one line
saying so, exit status 1, ``--traceback`` shows it).

:class:`EpisodicAirError` subclasses :class:`ValueError`, so code that catches bad values catches
the project's errors too. The hierarchy (each class stays in the module of what it checks):

* :class:`OptionError` -- a command-line option's value (here);
* :class:`PathError` -- a named file or folder that is missing or of the wrong kind (here);
* :class:`PlanError` -- an errand plan (here);
* ``ConfigError`` (:mod:`episodic_air.config`), ``MapError`` (:mod:`episodic_air.world.office_map`),
  ``RouteError`` (:mod:`episodic_air.routes`), ``TaskError`` (:mod:`episodic_air.task`),
  ``SchemaError`` (:mod:`episodic_air.behavior.schemata`), ``LogError`` (:mod:`episodic_air.logs.topics`),
  ``ObservationError`` (:mod:`episodic_air.episodic.subsystem`), ``MemoryFileError`` and
  ``MemoryFormatError`` (:mod:`episodic_air.memory.errors`).

:func:`bad_input` marks the checks of a command: inside it, a plain :class:`ValueError` or an
:class:`OSError` on a named path (raised by a check that does not yet use the project's types) is
bad input and re-raised as the project's error. Light on purpose: the standard library only, so
that the command line imports it at start-up.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["EpisodicAirError", "OptionError", "PathError", "PlanError", "bad_input", "one_line"]


def one_line(text: str) -> str:
    """``text`` on one line: line breaks (and the characters ``str.splitlines`` counts as such) as spaces."""
    return " ".join(part.strip() for part in str(text).splitlines())


class EpisodicAirError(ValueError):
    """Bad input the project refuses: a one-line message naming the file, field, row or option."""


class OptionError(EpisodicAirError):
    """A command-line option's value is not one the command takes, e.g. ``"--peers: unknown peer 'hal'"``."""


class PathError(EpisodicAirError):
    """A named file or folder is missing, unreadable or of the wrong kind, e.g.
    ``"runs/x.csv: no such file"``."""


class PlanError(EpisodicAirError):
    """An errand plan (rooms to visit, the legs between them) cannot be driven, e.g. ``"--plan: leg 1 -> 3: ..."``."""


@contextmanager
def bad_input(kind: type[EpisodicAirError] = EpisodicAirError) -> Iterator[None]:
    """Inside the block, a plain :class:`ValueError` is re-raised as ``kind`` (same message, one line), an
    :class:`OSError` on a named path as :class:`PathError` (``"PATH: STRERROR"``); the project's own errors
    and every other exception pass unchanged (a ``KeyError`` in a check is still a bug)."""
    try:
        yield
    except EpisodicAirError:
        raise
    except OSError as exc:
        if exc.filename is None:
            raise
        raise PathError(one_line(f"{exc.filename}: {exc.strerror or exc}")) from exc
    except ValueError as exc:
        if type(exc) is not ValueError:  # a subclass (a decoding error, ...) is not a check's refusal
            raise
        raise kind(one_line(str(exc))) from exc
