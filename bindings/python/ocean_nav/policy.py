"""The learned policy: load an ONNX policy (ONNX Runtime or the library's built-in forward pass)
and fly it with agents that build the observations the policy was trained with."""

from __future__ import annotations

import ctypes
import importlib.util
import os
from pathlib import Path

import numpy as np

from . import _native as N
from ._handle import Handle
from ._native import ActionSelection, PolicyBackend, lib
from ._util import enum_code, struct_with
from .errors import check
from .field import Field
from .glider import _state

PolicyOptions = N.OceanNavPolicyOptions
PolicyInfo = N.OceanNavPolicyInfo
AgentOptions = N.OceanNavAgentOptions
PolicyOptions.__doc__ = '``OceanNavPolicyOptions``: how to load a policy (backend, ONNX Runtime library, threads).'
PolicyInfo.__doc__ = "``OceanNavPolicyInfo``: a loaded policy's contract: patch, actions, history, step, vehicle."
AgentOptions.__doc__ = '``OceanNavAgentOptions``: action selection, vehicles and seed of an agent.'

_DP = ctypes.POINTER(ctypes.c_double)
_FP = ctypes.POINTER(ctypes.c_float)


def onnxruntime_library() -> str | None:
    """The ONNX Runtime shared library to use when none is given: ``ORT_DYLIB_PATH``, else the
    one inside an installed ``onnxruntime`` Python package (found without importing it), else
    None (the library then tries the system's search path)."""
    env = os.environ.get("ORT_DYLIB_PATH")
    if env:
        return env
    spec = importlib.util.find_spec("onnxruntime")
    if spec is None or not spec.submodule_search_locations:
        return None
    for location in spec.submodule_search_locations:
        found = sorted(Path(location, "capi").glob("libonnxruntime.so*")) + sorted(Path(location, "capi").glob("onnxruntime.dll"))
        if found:
            return str(found[0])
    return None


class Policy(Handle):
    """A loaded policy (``OceanNavPolicy``). Immutable: may be shared between threads; agents
    made from it keep the model after the policy is closed."""

    _kind = "policy"

    def __init__(self, path, backend="onnx_runtime", runtime_library_path: str | os.PathLike | None = None, intra_op_threads: int = 1):
        """Loads the ONNX policy at ``path`` and checks it against the ocean-nav policy contract
        (``ocean_nav_policy_load``). ``backend``: ``"onnx_runtime"`` (any model that meets the
        contract; ONNX Runtime from ``runtime_library_path`` or :func:`onnxruntime_library`) or
        ``"builtin"`` (the library's own forward pass, models written by ocean-nav only)."""
        options = PolicyOptions()
        check(lib.ocean_nav_policy_options_default(ctypes.byref(options)), "ocean_nav_policy_options_default")
        options.backend = enum_code(PolicyBackend, backend)
        options.intra_op_threads = intra_op_threads
        if runtime_library_path is None and options.backend == PolicyBackend.ONNX_RUNTIME:
            runtime_library_path = onnxruntime_library()
        # The bytes live in this frame for the duration of the call (the library copies the path).
        runtime = os.fsencode(runtime_library_path) if runtime_library_path is not None else None
        options.runtime_library_path = runtime
        out = ctypes.POINTER(N.OceanNavPolicy)()
        check(lib.ocean_nav_policy_load(os.fsencode(path), ctypes.byref(options), ctypes.byref(out)), "ocean_nav_policy_load")
        super().__init__(out, lib.ocean_nav_policy_free)
        self.path = os.fspath(path)
        self.info, self.turn_rates_radps = self._describe()

    def _describe(self) -> tuple[PolicyInfo, np.ndarray]:
        info = PolicyInfo()
        needed = ctypes.c_size_t(0)
        status = lib.ocean_nav_policy_info(self.pointer, ctypes.byref(info), None, 0, ctypes.byref(needed))
        if status != N.Status.BUFFER_TOO_SMALL:
            check(status, "ocean_nav_policy_info")
        rates = np.zeros(needed.value)
        check(lib.ocean_nav_policy_info(self.pointer, ctypes.byref(info), rates.ctypes.data_as(_DP), rates.size, ctypes.byref(needed)), "ocean_nav_policy_info")
        return info, rates

    @property
    def num_actions(self) -> int:
        """Number of discrete actions (turn rates) of the policy."""
        return int(self.info.num_actions)

    def observe(self, field: Field, state, goal, t_s: float, speed_mps: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """One observation as this policy's agents build it (``ocean_nav_policy_observe``): the
        patch (3, P, P) float32 (current east, current north, map; rows south → north) and the
        vehicle vector (V,) float32 of the vehicle at ``state`` heading for ``goal`` at ``t_s``
        (``speed_mps`` 0: the training speed). The network takes the last T of them."""
        p, v = int(self.info.patch_size), int(self.info.vehicle_features)
        patch = np.zeros((3, p, p), dtype=np.float32)
        vehicle = np.zeros(v, dtype=np.float32)
        gx, gy = (float(g) for g in goal)
        check(
            lib.ocean_nav_policy_observe(
                self.pointer,
                field.pointer,
                ctypes.byref(_state(state)),
                float(speed_mps),
                gx,
                gy,
                float(t_s),
                patch.ctypes.data_as(_FP),
                patch.size,
                vehicle.ctypes.data_as(_FP),
                vehicle.size,
            ),
            "ocean_nav_policy_observe",
        )
        return patch, vehicle


class Agent(Handle):
    """Flies a policy (``OceanNavAgent``): keeps the observation history of its vehicle(s).
    Mutable: one thread at a time; :meth:`reset` between missions."""

    _kind = "agent"

    def __init__(self, policy: Policy, selection="greedy", vehicle_count: int = 1, seed: int = 0, speed_mps: float = 0.0):
        """``selection``: ``"greedy"`` (most probable action) or ``"sample"`` (seeded draws);
        ``vehicle_count`` > 1 for :meth:`act_batch`; ``speed_mps`` 0 for the policy's training speed."""
        options = AgentOptions()
        check(lib.ocean_nav_agent_options_default(ctypes.byref(options)), "ocean_nav_agent_options_default")
        options = struct_with(
            AgentOptions, options, {"selection": enum_code(ActionSelection, selection), "vehicle_count": vehicle_count, "seed": seed, "speed_mps": speed_mps}
        )
        out = ctypes.POINTER(N.OceanNavAgent)()
        check(lib.ocean_nav_agent_new(policy.pointer, ctypes.byref(options), ctypes.byref(out)), "ocean_nav_agent_new")
        super().__init__(out, lib.ocean_nav_agent_free)
        self.options = options
        self.turn_rates_radps = policy.turn_rates_radps.copy()
        self.dt_s = float(policy.info.dt_s)

    def reset(self) -> None:
        """Forgets the observation history (and re-seeds the sampler)."""
        check(lib.ocean_nav_agent_reset(self.pointer), "ocean_nav_agent_reset")

    def act(self, field: Field, state, goal, t_s: float) -> tuple[float, np.ndarray]:
        """One decision for the vehicle at ``state`` (``[x_m, y_m, heading_rad]``) heading for
        ``goal`` at ``t_s``: the commanded turn rate (rad/s) and the K action probabilities.
        Call once per step of the policy's ``dt_s``."""
        gx, gy = (float(v) for v in goal)
        turn = ctypes.c_double(0.0)
        probs = np.zeros(self.turn_rates_radps.size)
        check(
            lib.ocean_nav_agent_act(
                self.pointer, field.pointer, ctypes.byref(_state(state)), gx, gy, float(t_s), ctypes.byref(turn), probs.ctypes.data_as(_DP), probs.size
            ),
            "ocean_nav_agent_act",
        )
        return turn.value, probs

    def act_batch(self, field: Field, states, goals, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Decisions for every vehicle of a batch agent in one inference: ``states`` (N, 3),
        ``goals`` (N, 2) → turn rates (N,) and probabilities (N, K)."""
        states = np.ascontiguousarray(states, dtype=np.float64).reshape(-1, 3)
        goals = np.ascontiguousarray(goals, dtype=np.float64).reshape(-1, 2)
        if goals.shape[0] != states.shape[0]:
            raise ValueError(f"{states.shape[0]} states but {goals.shape[0]} goals")
        count = states.shape[0]
        packed = (N.OceanNavState * max(count, 1))(*(N.OceanNavState(*row) for row in states))
        turns = np.zeros(count)
        probs = np.zeros((count, self.turn_rates_radps.size))
        check(
            lib.ocean_nav_agent_act_batch(
                self.pointer,
                field.pointer,
                packed,
                goals.ctypes.data_as(_DP),
                count,
                float(t_s),
                turns.ctypes.data_as(_DP),
                probs.ctypes.data_as(_DP),
                probs.size,
            ),
            "ocean_nav_agent_act_batch",
        )
        return turns, probs
