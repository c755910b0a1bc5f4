"""A gymnasium environment over the library's glider simulator: the same dynamics, integrator,
fields and mission rules the library uses for planning and evaluation, so other reinforcement
learning algorithms can be trained and compared on the same missions.

>>> import gymnasium, ocean_nav.env
>>> env = gymnasium.make("OceanNav-v0", pattern="meander")
>>> observation, info = env.reset(seed=1)

``gymnasium.make("ocean_nav:OceanNav-v0")`` works without importing this module first
(importing ``ocean_nav`` registers the id). Requires ``gymnasium`` (``pip install
ocean-nav[gym]``); the ``"human"`` render mode also needs ``pygame``.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import gymnasium
import numpy as np
from gymnasium import spaces

from ._gym_registration import ENV_ID, MAX_EPISODE_STEPS
from ._native import Medium, Outcome, PatternKind
from ._util import enum_code
from .field import Field
from .glider import glider_params, step
from .mission import MissionOptions, mission_options

# Observation vector, in this order (float32):
OBSERVATION_NAMES = (
    "goal_dx_km",  # goal minus vehicle position, east (km)
    "goal_dy_km",  # goal minus vehicle position, north (km)
    "cos_heading",
    "sin_heading",
    "current_u_mps",  # current at the vehicle, east (m/s)
    "current_v_mps",  # current at the vehicle, north (m/s)
    "time_left_fraction",  # remaining fraction of the mission's time limit
)


# Bound of the current components in the observation space (m/s).
MAX_CURRENT_MPS = 10.0
# Bound of every component of the policy observation (normalised currents, map, vehicle
# features): far beyond what the library's observation builder produces for real currents.
POLICY_OBSERVATION_BOUND = 100.0
# What ``randomize_field=True`` draws from at each reset.
DEFAULT_RANDOMIZATION = {
    "patterns": ("vortex", "meander", "spin", "centripetal", "double_gyre", "uniform"),
    "peak_speed_mps": (0.2, 1.2),
    "direction_rad": (-math.pi, math.pi),
}


def segment_entry(p0: np.ndarray, p1: np.ndarray, goal: np.ndarray, radius_m: float) -> float | None:
    """First fraction α ∈ [0, 1] at which the segment p0 → p1 comes within ``radius_m`` of
    ``goal`` (None if it does not): the library's goal test of a step (missions::rollout)."""
    d = p1 - p0
    f = p0 - goal
    c = f @ f - radius_m * radius_m
    if c <= 0.0:
        return 0.0
    a = d @ d
    if a == 0.0:
        return None
    b = 2.0 * (f @ d)
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return None
    alpha = (-b - math.sqrt(disc)) / (2.0 * a)
    return alpha if 0.0 <= alpha <= 1.0 else None


class OceanNavEnv(gymnasium.Env):
    """Fly a glider to a goal through a current field.

    Each episode is a mission: a random start (position and heading) and goal in water, at
    least ``min_start_goal_distance_m`` apart and ``margin_m`` inside ``bounds_m`` (or the ones
    given by ``reset(options={"start": (x, y, heading), "goal": (x, y)})``). The vehicle, step,
    time limit and goal radius come from ``mission`` (default: the library's default mission).

    Actions: the turn rate (rad/s) in ``[-limit, limit]`` (``Box``), or, with ``actions`` (a
    list of turn rates), an index into it (``Discrete``). Observations: the float32 vector
    :data:`OBSERVATION_NAMES`; or, with ``observer`` (an :class:`ocean_nav.Policy`), the paper's
    observation exactly as that policy sees it, built by the library's observation builder
    (``ocean_nav_policy_observe``): a ``Dict`` of ``"field"`` (T, 3, P, P) and ``"vehicle"``
    (T, V), the last T steps oldest first (the first repeated at the start of an episode).

    An episode terminates when a step reaches the goal circle (the library's swept test), runs
    aground or leaves the domain, and is truncated at the time limit or when the field's data
    ends. Reward per step: the progress towards the goal as a fraction of the start distance,
    plus 1 on reaching the goal and −1 on grounding or leaving the domain.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(
        self,
        field: Field | None = None,
        *,
        pattern: str = "vortex",
        field_options: dict | None = None,
        obstacles: Sequence = (),
        bounds_m: tuple[float, float, float, float] | None = None,  # default: the field's extent
        mission: MissionOptions | None = None,
        actions: Sequence[float] | None = None,
        min_start_goal_distance_m: float = 2000.0,
        margin_m: float = 250.0,
        observer=None,
        render_mode: str | None = None,
        randomize_field: bool | dict | None = None,
        render_size_px: int = 400,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} is not one of {self.metadata['render_modes']} (or None)")
        self.render_mode = render_mode
        self.render_size_px = int(render_size_px)
        self._owns_field = field is None
        self._pattern = pattern
        self._field_options = dict(field_options or {})
        self._obstacles = tuple(obstacles)
        self.randomization = self._randomization(randomize_field)
        if self.randomization is not None and field is not None:
            raise ValueError("randomize_field needs the environment to make its own fields: do not pass field")
        self.field = Field.analytic(pattern, self._obstacles, **self._field_options) if field is None else field
        self.field_parameters = {"pattern": pattern, **self._field_options}
        self._given_bounds = bounds_m is not None
        if bounds_m is None:
            info = self.field.info()
            bounds_m = (info.x_min_m, info.x_max_m, info.y_min_m, info.y_max_m)
        self.bounds_m = tuple(float(b) for b in bounds_m)
        self.mission_template = mission_options() if mission is None else MissionOptions.from_buffer_copy(bytes(mission))
        m = self.mission_template
        self.params = glider_params(speed_mps=m.speed_mps, max_turn_rate_radps=m.max_turn_rate_radps, integrator=m.integrator)
        self.min_start_goal_distance_m = float(min_start_goal_distance_m)
        self.margin_m = float(margin_m)
        limit = m.max_turn_rate_radps
        if actions is None:
            self.turn_rates = None
            self.action_space = spaces.Box(-limit, limit, shape=(1,), dtype=np.float32)
        else:
            self.turn_rates = np.asarray(actions, dtype=np.float64).reshape(-1)
            if self.turn_rates.size == 0 or not np.all(np.isfinite(self.turn_rates)):
                raise ValueError("actions must be a non-empty list of finite turn rates (rad/s)")
            self.action_space = spaces.Discrete(self.turn_rates.size)
        x0, x1, y0, y1 = self.bounds_m
        reach_km = math.hypot(x1 - x0, y1 - y0) / 1000.0
        # No ocean current comes near 10 m/s; the bound only keeps the space finite.
        high = np.array([reach_km, reach_km, 1, 1, MAX_CURRENT_MPS, MAX_CURRENT_MPS, 1], dtype=np.float32)
        low = np.array([-reach_km, -reach_km, -1, -1, -MAX_CURRENT_MPS, -MAX_CURRENT_MPS, 0], dtype=np.float32)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.observer = observer
        self._history = None
        if observer is not None:
            t, p, v = int(observer.info.history_length), int(observer.info.patch_size), int(observer.info.vehicle_features)
            b = POLICY_OBSERVATION_BOUND
            self.observation_space = spaces.Dict(
                {
                    "field": spaces.Box(-b, b, shape=(t, 3, p, p), dtype=np.float32),
                    "vehicle": spaces.Box(-b, b, shape=(t, v), dtype=np.float32),
                }
            )
        self.state = np.zeros(3)
        self.t_s = 0.0
        self.goal = np.zeros(2)
        self._episode_over = True  # until the first reset
        self._reset_once = False
        self._track: list[tuple[float, float]] = []
        self._window = None
        self._clock = None

    @staticmethod
    def _randomization(spec) -> dict | None:
        """The per-reset field randomisation: None, or patterns and value ranges to draw from."""
        if spec is None or spec is False:
            return None
        if spec is True:
            return {k: tuple(v) for k, v in DEFAULT_RANDOMIZATION.items()}
        if not isinstance(spec, dict):
            raise TypeError("randomize_field is True, False, None or a dict of 'patterns' and option ranges")
        out = {"patterns": tuple(spec.get("patterns", DEFAULT_RANDOMIZATION["patterns"]))}
        if not out["patterns"]:
            raise ValueError("randomize_field['patterns'] is empty")
        for name in out["patterns"]:
            enum_code(PatternKind, name)  # raises for an unknown pattern
        for key, value in spec.items():
            if key == "patterns":
                continue
            lo, hi = (float(v) for v in value)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise ValueError(f"randomize_field[{key!r}] must be a finite range (low, high), got {value!r}")
            out[key] = (lo, hi)
        return out

    def _new_random_field(self) -> None:
        """Replaces the field by one drawn from the randomisation with the env's generator."""
        r = self.randomization
        pattern = r["patterns"][int(self.np_random.integers(len(r["patterns"])))]
        drawn = {k: float(self.np_random.uniform(*r[k])) for k in r if k != "patterns"}
        field = Field.analytic(pattern, self._obstacles, **{**self._field_options, **drawn})
        self.field.close()
        self.field = field
        self.field_parameters = {"pattern": pattern, **self._field_options, **drawn}
        if not self._given_bounds:
            info = field.info()
            self.bounds_m = (info.x_min_m, info.x_max_m, info.y_min_m, info.y_max_m)

    @classmethod
    def for_policy(cls, policy, field: Field | None = None, policy_observation: bool = False, **kwargs) -> "OceanNavEnv":
        """An environment with the action set, step and vehicle a policy was trained with
        (``policy`` is an :class:`ocean_nav.Policy`), so other algorithms can be compared with
        it on the same missions; with ``policy_observation``, also its observation (the
        ``observer`` of the constructor); ``kwargs`` as for the constructor."""
        if policy_observation:
            kwargs["observer"] = policy
        info = policy.info
        given = kwargs.pop("mission", None)
        template = mission_options() if given is None else MissionOptions.from_buffer_copy(bytes(given))
        template.dt_s, template.speed_mps, template.max_turn_rate_radps = info.dt_s, info.speed_mps, info.max_turn_rate_radps
        return cls(field, mission=template, actions=list(policy.turn_rates_radps), **kwargs)

    # -- episode ------------------------------------------------------------------------------

    def _water(self, x_m: float, y_m: float, t_s: float) -> bool:
        return bool(self.field.sample(x_m, y_m, t_s).medium == Medium.WATER)

    def _random_mission(self) -> tuple[np.ndarray, np.ndarray]:
        x0, x1, y0, y1 = self.bounds_m
        lo = np.array([x0 + self.margin_m, y0 + self.margin_m])
        hi = np.array([x1 - self.margin_m, y1 - self.margin_m])
        if np.any(hi <= lo):
            raise ValueError(f"bounds {self.bounds_m} leave no room inside the {self.margin_m} m margin")
        t0 = self.mission_template.start_time_s
        for _ in range(1000):
            start = self.np_random.uniform(lo, hi)
            goal = self.np_random.uniform(lo, hi)
            if np.hypot(*(goal - start)) < self.min_start_goal_distance_m:
                continue
            if self._water(*start, t0) and self._water(*goal, t0):
                heading = self.np_random.uniform(-math.pi, math.pi)
                return np.array([start[0], start[1], heading]), goal
        raise RuntimeError("no start and goal in water found in 1000 tries: check bounds, margin and distance")

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = options or {}
        if self.randomization is not None:
            self._new_random_field()
        if "start" in options or "goal" in options:
            start = np.asarray(options["start"], dtype=np.float64).reshape(-1)
            if start.size == 2:
                start = np.append(start, 0.0)
            self.state, self.goal = start.reshape(3).copy(), np.asarray(options["goal"], dtype=np.float64).reshape(2).copy()
            t0 = self.mission_template.start_time_s
            for name, point in (("start", self.state[:2]), ("goal", self.goal)):
                if not self._water(point[0], point[1], t0):
                    raise ValueError(f"{name} {tuple(point)} is not in water at t = {t0} s")
        else:
            self.state, self.goal = self._random_mission()
        self.t_s = float(self.mission_template.start_time_s)
        self.start_distance_m = max(float(np.hypot(*(self.goal - self.state[:2]))), 1e-9)
        self.distance_m = self.start_distance_m
        self.steps = 0
        self._history = None
        self._episode_over = False
        self._reset_once = True
        self._track = [(float(self.state[0]), float(self.state[1]))]
        observation = self._observe()
        if self.render_mode == "human":
            self.render()
        return observation, self._info(None)

    def _turn_rate(self, action) -> float:
        if self.turn_rates is None:
            return float(np.clip(np.asarray(action, dtype=np.float64).reshape(-1)[0], -self.params.max_turn_rate_radps, self.params.max_turn_rate_radps))
        return float(self.turn_rates[int(action)])

    def step(self, action):
        if self._episode_over:
            raise RuntimeError(
                "step() after the episode ended (terminated or truncated): call reset() first"
                if self._reset_once
                else "step() before reset(): call reset() first"
            )
        m = self.mission_template
        end_s = m.start_time_s + m.time_limit_s
        dt = min(m.dt_s, end_s - self.t_s)
        u = self._turn_rate(action)
        result = step(self.field, self.state, u, self.t_s, dt, self.params)
        p0, p1 = self.state[:2], result.state[:2]
        self.state = result.state
        self.steps += 1
        alpha = segment_entry(p0, p1, self.goal, m.goal_radius_m)
        outcome = None
        if alpha is not None:
            self.t_s += alpha * dt
            outcome = Outcome.REACHED
        else:
            self.t_s += dt
            if result.medium == Medium.LAND:
                outcome = Outcome.GROUNDED
            elif result.medium == Medium.OUTSIDE_DOMAIN:
                outcome = Outcome.LEFT_DOMAIN
            elif result.medium == Medium.OUTSIDE_TIME:
                outcome = Outcome.FIELD_TIME_EXHAUSTED
            elif self.t_s >= end_s - 1e-9:
                outcome = Outcome.TIMED_OUT
        previous = self.distance_m
        self.distance_m = float(np.hypot(*(self.goal - p1)))
        reward = (previous - self.distance_m) / self.start_distance_m
        if outcome is Outcome.REACHED:
            reward += 1.0
        elif outcome in (Outcome.GROUNDED, Outcome.LEFT_DOMAIN):
            reward -= 1.0
        terminated = outcome in (Outcome.REACHED, Outcome.GROUNDED, Outcome.LEFT_DOMAIN)
        truncated = outcome in (Outcome.TIMED_OUT, Outcome.FIELD_TIME_EXHAUSTED)
        self._episode_over = terminated or truncated
        self._track.append((float(p1[0]), float(p1[1])))
        observation = self._observe()
        if self.render_mode == "human":
            self.render()
        return observation, float(reward), terminated, truncated, self._info(outcome, u)

    # -- observation --------------------------------------------------------------------------

    def _observe(self):
        if self.observer is not None:
            return self._observe_as_policy()
        sample = self.field.sample(self.state[0], self.state[1], self.t_s)
        current = sample.velocity_mps if sample.medium == Medium.WATER else (0.0, 0.0)
        m = self.mission_template
        left = (m.start_time_s + m.time_limit_s - self.t_s) / m.time_limit_s
        dx, dy = (self.goal - self.state[:2]) / 1000.0
        heading = self.state[2]
        observation = [dx, dy, math.cos(heading), math.sin(heading), current[0], current[1], left]
        return np.clip(np.array(observation, dtype=np.float32), self.observation_space.low, self.observation_space.high)

    def _observe_as_policy(self) -> dict[str, np.ndarray]:
        patch, vehicle = self.observer.observe(self.field, self.state, self.goal, self.t_s, speed_mps=self.mission_template.speed_mps)
        b = POLICY_OBSERVATION_BOUND
        patch, vehicle = np.clip(patch, -b, b), np.clip(vehicle, -b, b)
        if self._history is None:
            t = self.observation_space["field"].shape[0]
            self._history = {"field": np.repeat(patch[None], t, axis=0), "vehicle": np.repeat(vehicle[None], t, axis=0)}
        else:
            for key, value in (("field", patch), ("vehicle", vehicle)):
                self._history[key] = np.concatenate([self._history[key][1:], value[None]], axis=0)
        return {key: value.copy() for key, value in self._history.items()}

    def _info(self, outcome: Outcome | None, turn_rate_radps: float | None = None) -> dict[str, Any]:
        return {
            "state": self.state.copy(),
            "t_s": self.t_s,
            "goal": self.goal.copy(),
            "distance_m": self.distance_m,
            "steps": self.steps,
            "outcome": outcome,
            "turn_rate_radps": turn_rate_radps,
            "field": dict(self.field_parameters),
        }

    # -- rendering ----------------------------------------------------------------------------

    def render(self):
        """The current frame: with ``render_mode="rgb_array"`` an ``(H, W, 3)`` uint8 image of
        the current speed (dark blue slow to yellow fast), land (grey), outside the data
        (black), the track (white), the goal circle (green) and the vehicle (red, with its
        heading); with ``"human"`` the same frame in a pygame window (returns None)."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() without a render_mode: pass render_mode='rgb_array' or 'human' to the constructor")
            return None
        frame = self._frame()
        if self.render_mode == "rgb_array":
            return frame
        self._show(frame)
        return None

    def _frame(self) -> np.ndarray:
        from ._render import draw_frame

        return draw_frame(self.field, self.bounds_m, self.t_s, self._track, self.state, self.goal, self.mission_template.goal_radius_m, self.render_size_px)

    def _show(self, frame: np.ndarray) -> None:
        try:
            import pygame
        except ImportError as e:
            raise gymnasium.error.DependencyNotInstalled('render_mode="human" needs pygame: pip install pygame') from e
        if self._window is None:
            pygame.init()
            pygame.display.init()
            self._window = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            pygame.display.set_caption("ocean-nav")
            self._clock = pygame.time.Clock()
        surface = pygame.surfarray.make_surface(np.transpose(frame, (1, 0, 2)))
        self._window.blit(surface, (0, 0))
        pygame.event.pump()
        pygame.display.flip()
        self._clock.tick(self.metadata["render_fps"])

    def close(self):
        """Closes the window (human rendering) and the field the environment made."""
        if self._window is not None:
            import pygame

            pygame.display.quit()
            pygame.quit()
            self._window = None
        if self._owns_field:
            self.field.close()
        super().close()


def register_envs() -> None:
    """Registers ``OceanNav-v0`` with gymnasium (idempotent; done when ``ocean_nav`` is imported)."""
    from ._gym_registration import register

    register()


register_envs()
__all__ = ["ENV_ID", "MAX_EPISODE_STEPS", "OBSERVATION_NAMES", "OceanNavEnv", "register_envs", "segment_entry"]
