"""Errors from the library: one exception class per status code, each carrying the status, the C
function that failed and the library's message (``ocean_nav_last_error``)."""

from __future__ import annotations

import ctypes

from ._native import Status, lib


class OceanNavError(Exception):
    """A call into libocean_nav failed.

    ``status`` is the :class:`Status` the C function returned, ``function`` its name, and
    ``message`` the library's description of what went wrong (the thread's last error).
    """

    status: Status = Status.INTERNAL

    def __init__(self, status: int, function: str, message: str):
        self.status = Status(status) if status in Status._value2member_map_ else status
        self.function = function
        self.message = message
        name = self.status.name if isinstance(self.status, Status) else "unknown"
        self._text = f"{message or function + ': ' + status_str(status)} (status {int(status)}, {name})"
        super().__init__(self._text)

    def __str__(self) -> str:
        return self._text

    def __reduce__(self):  # picklable (multiprocessing), despite the three-argument constructor
        return (type(self), (int(self.status), self.function, self.message))


class NullPointerError(OceanNavError):
    status = Status.NULL_POINTER


class InvalidArgumentError(OceanNavError, ValueError):
    status = Status.INVALID_ARGUMENT


class BufferTooSmallError(OceanNavError):
    status = Status.BUFFER_TOO_SMALL


class PanicError(OceanNavError):
    status = Status.PANIC


class OceanNavFileNotFoundError(OceanNavError):
    status = Status.FILE_NOT_FOUND


class MalformedFileError(OceanNavError, ValueError):
    status = Status.MALFORMED_FILE


class MissingVariableError(OceanNavError):
    status = Status.MISSING_VARIABLE


class GridMismatchError(OceanNavError, ValueError):
    status = Status.GRID_MISMATCH


class UnsupportedError(OceanNavError):
    status = Status.UNSUPPORTED


class EmptySelectionError(OceanNavError, ValueError):
    status = Status.EMPTY_SELECTION


class OutsideDomainError(OceanNavError, ValueError):
    status = Status.OUTSIDE_DOMAIN


class OnLandError(OceanNavError, ValueError):
    status = Status.ON_LAND


class NotConvergedError(OceanNavError):
    status = Status.NOT_CONVERGED


class UnreachableError(OceanNavError):
    status = Status.UNREACHABLE


class RuntimeUnavailableError(OceanNavError, RuntimeError):
    status = Status.RUNTIME_UNAVAILABLE


class ModelContractError(OceanNavError, ValueError):
    status = Status.MODEL_CONTRACT


class InferenceFailedError(OceanNavError, RuntimeError):
    status = Status.INFERENCE_FAILED


class InternalError(OceanNavError, RuntimeError):
    status = Status.INTERNAL


class TooLargeError(OceanNavError, ValueError):
    """The request exceeds a documented size or memory limit (``ocean_nav_set_memory_limit``)."""

    status = Status.TOO_LARGE


# Status code -> exception class; codes a newer library may add fall back to OceanNavError.
ERRORS: dict[int, type[OceanNavError]] = {
    cls.status: cls for cls in OceanNavError.__subclasses__() if cls.status is not Status.OK
}


def status_str(status: int) -> str:
    """The library's static description of a status code (``ocean_nav_status_str``)."""
    return lib.ocean_nav_status_str(int(status)).decode("utf-8", "replace")


def last_error() -> str:
    """The calling thread's last error message (``ocean_nav_last_error``)."""
    needed = ctypes.c_size_t(0)
    lib.ocean_nav_last_error(None, 0, ctypes.byref(needed))
    for _ in range(3):  # a second try only if the message changed in between (it cannot, on one thread)
        buf = ctypes.create_string_buffer(max(needed.value, 1))
        status = lib.ocean_nav_last_error(buf, len(buf), ctypes.byref(needed))
        if status == Status.OK:
            return buf.value.decode("utf-8", "replace")
        if status != Status.BUFFER_TOO_SMALL:
            break
    return ""


def check(status: int, function: str) -> None:
    """Raises the exception of ``status`` (with the thread's last message) unless it is OK."""
    if status != Status.OK:
        raise ERRORS.get(status, OceanNavError)(status, function, last_error())
