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


class NullPointerError(OceanNavError, ValueError):
    """A required pointer was NULL (from Python: a closed or missing handle)."""

    status = Status.NULL_POINTER


class InvalidArgumentError(OceanNavError, ValueError):
    """An argument is out of range: NaN or infinite, negative speed or dt, unknown code."""

    status = Status.INVALID_ARGUMENT


class BufferTooSmallError(OceanNavError, ValueError):
    """An output buffer was too small (the binding sizes its buffers: a bug if seen)."""

    status = Status.BUFFER_TOO_SMALL


class PanicError(OceanNavError, RuntimeError):
    """A Rust panic was caught at the C boundary (a bug: please report it with the message)."""

    status = Status.PANIC


class OceanNavFileNotFoundError(OceanNavError, FileNotFoundError):
    """A file does not exist or cannot be opened; also a :class:`FileNotFoundError`."""

    status = Status.FILE_NOT_FOUND


class MalformedFileError(OceanNavError, ValueError):
    """A file is not of the expected format, or is truncated or corrupt."""

    status = Status.MALFORMED_FILE


class MissingVariableError(OceanNavError, KeyError):
    """A variable or dimension the file should have is missing; also a :class:`KeyError`."""

    status = Status.MISSING_VARIABLE


class GridMismatchError(OceanNavError, ValueError):
    """Grids or arrays whose shapes do not fit together."""

    status = Status.GRID_MISMATCH


class UnsupportedError(OceanNavError, ValueError):
    """Valid input this library does not support (a calendar, too wide an area, ...)."""

    status = Status.UNSUPPORTED


class EmptySelectionError(OceanNavError, ValueError):
    """A selection (time window, box) selects nothing, or the data are all fill or land."""

    status = Status.EMPTY_SELECTION


class OutsideDomainError(OceanNavError, ValueError):
    """A point or time lies outside the field's domain."""

    status = Status.OUTSIDE_DOMAIN


class OnLandError(OceanNavError, ValueError):
    """A point lies on land or inside an obstacle."""

    status = Status.ON_LAND


class NotConvergedError(OceanNavError, RuntimeError):
    """A solver stopped before meeting its tolerance."""

    status = Status.NOT_CONVERGED


class UnreachableError(OceanNavError, RuntimeError):
    """The goal cannot be reached within the horizon."""

    status = Status.UNREACHABLE


class RuntimeUnavailableError(OceanNavError, RuntimeError):
    """The ONNX Runtime library could not be loaded, or is too old."""

    status = Status.RUNTIME_UNAVAILABLE


class ModelContractError(OceanNavError, ValueError):
    """A model does not match the ocean-nav policy contract."""

    status = Status.MODEL_CONTRACT


class InferenceFailedError(OceanNavError, RuntimeError):
    """ONNX Runtime failed while running the model."""

    status = Status.INFERENCE_FAILED


class InternalError(OceanNavError, RuntimeError):
    """An internal invariant failed (a bug)."""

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
