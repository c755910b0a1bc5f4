"""Ownership of the library's opaque handles from Python."""

from __future__ import annotations

import ctypes
import threading
import weakref


class Handle:
    """Owns one opaque handle and releases it exactly once.

    Released deterministically by :meth:`close` or by leaving a ``with`` block, and otherwise
    when the object is garbage collected (or at interpreter exit). ``close`` may be called any
    number of times; using a closed handle raises ``ValueError``, never touches freed memory.
    """

    _kind = "handle"

    def __init__(self, pointer, free, keep_alive=()):
        if not pointer:
            raise ValueError(f"{self._kind}: NULL handle")
        self._pointer = pointer
        self._lock = threading.Lock()
        # weakref.finalize calls `free` at most once: from close(), at collection, or at exit.
        # It holds the pointer, not `self`, so it does not keep the object alive.
        self._finalizer = weakref.finalize(self, free, pointer)
        # Objects this handle depends on (e.g. the field a planner flies through) live as long.
        self._keep_alive = tuple(keep_alive)

    @property
    def pointer(self):
        """The raw ``ctypes`` pointer, for calls into ``ocean_nav._native.lib``."""
        if not self._finalizer.alive:
            raise ValueError(f"this {self._kind} is closed")
        return self._pointer

    @property
    def closed(self) -> bool:
        """True once the handle has been released."""
        return not self._finalizer.alive

    def close(self) -> None:
        """Releases the handle now (idempotent)."""
        with self._lock:
            self._finalizer()
            self._keep_alive = ()

    def __enter__(self):
        self.pointer  # noqa: B018 - raises when already closed
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self.closed else f"at 0x{ctypes.cast(self._pointer, ctypes.c_void_p).value or 0:x}"
        return f"<ocean_nav.{type(self).__name__} {state}>"
