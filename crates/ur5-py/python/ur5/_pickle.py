"""Unpickling of ur5's objects: their __reduce__ names restore(kind, state)."""

from . import _ur5


def restore(kind: str, state: bytes) -> object:
    """The ur5 object of class `kind` (a name in ur5) whose pickled state is `state`."""
    return getattr(_ur5, kind)._from_state(state)
