"""A named registry: items by name in registration order, registering a name twice raises.

The behavior library, the goal set and the figure registry are all this; each subclass names the
kind of item (for the messages) and the errors it raises, and may check an item before it goes in.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Generic, TypeVar

__all__ = ["Registry"]

T = TypeVar("T")


class Registry(Generic[T]):
    """Items by name. Subclasses set ``kind``, ``duplicate_error`` and ``unknown_error``."""

    kind = "item"
    duplicate_error: type[Exception] = ValueError
    unknown_error: type[Exception] = KeyError

    def __init__(self) -> None:
        self._items: dict[str, T] = {}

    def _add(self, name: str, item: T) -> T:
        if name in self._items:
            raise self.duplicate_error(f"{self.kind} '{name}' is already registered")
        self._items[name] = item
        return item

    def __getitem__(self, name: str) -> T:
        try:
            return self._items[name]
        except KeyError:
            known = ", ".join(self._items) or "none"
            raise self.unknown_error(f"unknown {self.kind} '{name}' (known: {known})") from None

    def __contains__(self, name: object) -> bool:
        return name in self._items

    def __iter__(self) -> Iterator[T]:
        return iter(self._items.values())

    def __len__(self) -> int:
        return len(self._items)

    def remove(self, name: str) -> T:
        """Unregister ``name`` and return its item (``unknown_error`` if it is not registered)."""
        item = self[name]
        del self._items[name]
        return item

    def names(self) -> list[str]:
        """Registered names in registration order."""
        return list(self._items)
