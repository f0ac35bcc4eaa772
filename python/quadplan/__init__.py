"""quadplan's worlds for Python: the Gymnasium API over the C++ environment.

    PYTHONPATH=build/python python3 -c 'import quadplan; print(quadplan.Env("scenarios/paper.yaml"))'

Env and VectorEnv follow Gymnasium's Env and vector API; with gymnasium importable their spaces
are gymnasium.spaces objects and the shipped scenarios are registered (quadplan/Paper-v0,
quadplan/Moving-v0). Without it everything works the same, with small stand-in spaces and
quadplan.make() for the ids. Bad input raises quadplan.InputError (a ValueError) with the text the
command line prints: "FILE:LINE: key.path: what is wrong".
"""

import json
import math
import numbers
import operator
import os

import numpy as np

from . import _build, _core
from ._core import ACTION_COUNT, ACTIONS, OUTCOMES, InputError

try:
    import gymnasium
except ImportError:  # not in Debian 12: everything below works without it
    gymnasium = None

if _build.LEARNING_MODULE:
    # The C++ side looks for it next to the running binary, which here is python3.
    _core.set_learning_module_path(_build.LEARNING_MODULE)

__all__ = ["Env", "VectorEnv", "Planner", "run", "bench", "make", "InputError", "ACTIONS",
           "OUTCOMES", "REGISTERED", "TRAJECTORY_COLUMNS"]

# The shipped scenarios by Gymnasium id.
REGISTERED = {
    "quadplan/Paper-v0": os.path.join(_build.SCENARIOS, "paper.yaml"),
    "quadplan/Moving-v0": os.path.join(_build.SCENARIOS, "moving.yaml"),
}

# The columns of run(..., trajectories=True)'s arrays: one row per decision, the last one the
# final state (action -1), as in a run folder's trajectory CSV.
TRAJECTORY_COLUMNS = ("time", "x", "y", "z", "vx", "vy", "vz", "action", "reward", "clearance")


class Box:
    """gymnasium.spaces.Box's fields, for when gymnasium is absent."""

    def __init__(self, low, high, shape, dtype):
        self.dtype = np.dtype(dtype)
        self.shape = tuple(shape)
        self.low = np.broadcast_to(np.asarray(low, self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, self.dtype), self.shape).copy()
        self.n = None

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and x.dtype == self.dtype and
                bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

    def __repr__(self):
        return f"Box({self.shape}, {self.dtype})"


class Discrete:
    """gymnasium.spaces.Discrete's fields (n actions 0 .. n-1), for when gymnasium is absent."""

    def __init__(self, n, shape=()):
        self.n = n
        self.shape = tuple(shape)
        self.dtype = np.dtype(np.int64)
        self.low = np.zeros(self.shape, self.dtype)
        self.high = np.full(self.shape, n - 1, self.dtype)
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)

    def sample(self):
        x = self._rng.integers(0, self.n, size=self.shape)
        return int(x) if self.shape == () else x

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and np.issubdtype(x.dtype, np.integer) and
                bool(np.all((x >= 0) & (x < self.n))))

    def __repr__(self):
        return f"Discrete({self.n})" if self.shape == () else f"Discrete({self.n}, {self.shape})"


def _box(low, high, shape, dtype):
    if gymnasium is not None:
        return gymnasium.spaces.Box(np.broadcast_to(np.asarray(low, dtype), shape),
                                    np.broadcast_to(np.asarray(high, dtype), shape), dtype=dtype)
    return Box(low, high, shape, dtype)


def _actions(num_envs=None):
    if gymnasium is None:
        return Discrete(ACTION_COUNT, () if num_envs is None else (num_envs,))
    if num_envs is None:
        return gymnasium.spaces.Discrete(ACTION_COUNT)
    return gymnasium.spaces.MultiDiscrete([ACTION_COUNT] * num_envs)


def _obs_bounds(core, obs_type):
    """Low and high of one observation: features are scaled, the state is in metres and m/s."""
    if obs_type == "features":
        # Velocity over terminal speed (can exceed 1 briefly), goal offset over the box's
        # diagonal, ranges over the sensor range.
        low = [-np.inf] * 3 + [-1.0] * 3 + [0.0] * core.rays
        high = [np.inf] * 3 + [1.0] * 3 + [1.0] * core.rays
        return np.array(low, np.float32), np.array(high, np.float32), np.float32
    return (np.full(core.obs_size, -np.inf), np.full(core.obs_size, np.inf), np.float64)


def _override_list(overrides):
    """{"planner.depth": 4, "planner": {"kind": "greedy"}} or ["planner.depth=4", ...]: a string
    value is YAML text as after --set, anything else becomes JSON (which YAML reads)."""
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{key}={value if isinstance(value, str) else json.dumps(value)}"
                for key, value in overrides.items()]
    if isinstance(overrides, (list, tuple)) and all(isinstance(o, str) for o in overrides):
        return list(overrides)
    raise TypeError("overrides: a dict of key.path -> value, or a list of 'key.path=value'")


_SEED_END = 2 ** 64  # seeds are 0 .. 2**64 - 1, as in a scenario's `seed`


def _whole(value, name, end, limits):
    """`value` as an int in [0, end): an integer (Python's, numpy's, a 0-d array) or a float that
    is a whole number. Anything else is refused with a message naming `name` (and the value),
    never truncated: InputError (a ValueError) for a number, TypeError for anything else."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    try:
        n = operator.index(value)
    except TypeError:
        if not isinstance(value, numbers.Real):
            raise TypeError(f"{name} = {value!r}: expected an integer in {limits}, "
                            f"got {type(value).__name__}") from None
        f = float(value)
        if not (math.isfinite(f) and f.is_integer()):
            raise InputError(f"{name} = {value!r}: must be a whole number in {limits}") from None
        n = int(f)
    if not 0 <= n < end:
        raise InputError(f"{name} = {n}: must be in {limits}")
    return n


def _action(value, name="action"):
    return _whole(value, name, ACTION_COUNT, f"[0, {ACTION_COUNT})")


def _seed(value, name="seed"):
    return _whole(value, name, _SEED_END, "[0, 2**64 - 1]")


def _action_array(actions, num_envs):
    """The actions as int64, each checked as Env.step checks its action, naming actions[i]."""
    a = np.asarray(actions)
    if a.ndim != 1:
        raise InputError(f"actions: expected a 1-d array of {num_envs} actions, got shape "
                         f"{a.shape}")
    if a.shape[0] != num_envs:
        raise InputError(f"actions: expected {num_envs}, got {a.shape[0]}")
    if a.dtype.kind in "iu":
        bad = np.flatnonzero((a < 0) | (a >= ACTION_COUNT))
        if bad.size:
            i = int(bad[0])
            raise InputError(f"actions[{i}] = {a[i]}: must be in [0, {ACTION_COUNT})")
        return a.astype(np.int64)
    return np.array([_action(x, f"actions[{i}]") for i, x in enumerate(a.tolist())], np.int64)


def _open(core, what):
    """The C++ object of an env, or a clear error once it is closed."""
    if core is None:
        raise RuntimeError(f"{what} after close()")
    return core


def _check_options(options):
    if options:
        raise ValueError(f"reset(options=...): quadplan takes no options, got {sorted(options)}")


_EnvBase = gymnasium.Env if gymnasium is not None else object


class Env(_EnvBase):
    """One quadplan environment with Gymnasium's API.

    reset(seed=s) flies the episode whose seed is s: the runner's episode with `"seed": s` in
    episodes.jsonl, bit for bit. reset() without a seed takes the next episode of the stream: at
    first the scenario's own episodes in order (as `quadplan run` flies them), after reset(seed=s)
    the episodes seeded by (s, 1), (s, 2), ...

    The observation is a read-only numpy view of the C++ buffer (no copy): the next step() or
    reset() overwrites it, so obs.copy() what you keep. obs_type "features" gives the learned
    planners' float32 features (6 + sensor.rays); "state" gives float64 position, velocity, goal
    and each sphere's centre, velocity and radius. The action is one of ACTIONS (Discrete(7)).
    info: outcome (OUTCOMES: running, reached, collision, out_of_bounds, time_limit), clearance
    (m, at the end of the step), min_clearance (m, over its physics steps), time (s), step
    (decisions so far), seed (of the episode).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5}

    def __init__(self, scenario_path, overrides=None, render_mode=None, obs_type="features",
                 render_size=(640, 480)):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: None or 'rgb_array', got {render_mode!r}")
        self._core = _core.Env(os.fspath(scenario_path), _override_list(overrides), obs_type,
                               render_mode is not None)
        self.render_mode = render_mode
        self.render_size = tuple(render_size)
        self.obs_type = obs_type
        self.metadata = dict(Env.metadata, render_fps=self._core.decision_rate)
        low, high, dtype = _obs_bounds(self._core, obs_type)
        self.observation_space = _box(low, high, low.shape, dtype)
        self.action_space = _actions()

    @property
    def name(self):
        return _open(self._core, "name").name

    @property
    def episode_seed(self):
        return _open(self._core, "episode_seed").episode_seed

    def reset(self, *, seed=None, options=None):
        core = _open(self._core, "reset()")
        seed = None if seed is None else _seed(seed)
        if gymnasium is not None:
            super().reset(seed=seed)
        _check_options(options)
        return core.reset(seed)

    def step(self, action):
        return _open(self._core, "step()").step(_action(action))

    def render(self):
        """The scene as `quadplan render` draws the episode's last decision: (H, W, 3) uint8."""
        core = _open(self._core, "render()")
        if self.render_mode is None:
            return None
        return core.render(*self.render_size)

    def close(self):
        self._core = None

    def __repr__(self):
        return f"quadplan.Env({self._core.name if self._core else 'closed'}, obs={self.obs_type})"


_VectorBase = gymnasium.vector.VectorEnv if gymnasium is not None else object


class VectorEnv(_VectorBase):
    """num_envs environments stepped in C++ on `threads` threads, the GIL released.

    Arrays have a first axis of num_envs. An episode that ends is reset in the same step
    (Gymnasium's same-step autoreset): the returned row is the new episode's first observation,
    info["final_obs"] holds the ended episode's last one where info["_final_obs"] is True, and
    info["outcome"] says how each step ended. Env i's seedless episodes are the scenario's
    episodes i, i + N, i + 2N, ...; reset(seed=s) starts env i at seed s + i (or seed[i] for a
    list), then continues like Env. The observations are read-only views, as in Env.
    """

    metadata = {"autoreset_mode": "same_step"}

    def __init__(self, scenario_path, num_envs, threads=1, overrides=None, obs_type="features"):
        self._core = _core.VectorEnv(os.fspath(scenario_path), _override_list(overrides),
                                     int(num_envs), int(threads), obs_type)
        self.num_envs = self._core.num_envs
        self.threads = self._core.threads
        self.obs_type = obs_type
        low, high, dtype = _obs_bounds(self._core, obs_type)
        self.single_observation_space = _box(low, high, low.shape, dtype)
        self.single_action_space = _actions()
        self.observation_space = _box(low, high, (self.num_envs,) + low.shape, dtype)
        self.action_space = _actions(self.num_envs)
        self._outcomes = np.array(OUTCOMES)

    def reset(self, *, seed=None, options=None):
        core = _open(self._core, "reset()")
        _check_options(options)
        if seed is None:
            seeds = []
        elif isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
        else:
            # Env i starts at seed + i, past 2**64 - 1 wrapping round to 0 as the seeds do.
            first = _seed(seed)
            seeds = [(first + i) % _SEED_END for i in range(self.num_envs)]
        core.reset(seeds)
        return core.obs(False), self._info(None)

    def step(self, actions):
        _open(self._core, "step()").step(_action_array(actions, self.num_envs))
        terminated, truncated = self._core.terminated(), self._core.truncated()
        done = terminated | truncated
        info = self._info(done)
        if done.any():
            info["final_obs"] = self._core.obs(True)
            info["_final_obs"] = done
        return self._core.obs(False), self._core.rewards(), terminated, truncated, info

    def _info(self, done):
        return {"outcome": self._outcomes[self._core.outcomes()],
                "clearance": self._core.clearances(), "time": self._core.times(),
                "seed": self._core.seeds()}

    def close(self, **kwargs):
        self._core = None


if gymnasium is not None and hasattr(gymnasium.vector, "AutoresetMode"):  # gymnasium >= 1.1
    VectorEnv.metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.SAME_STEP}


class Planner:
    """Any C++ planner, from a section as in a scenario's `planner:` ({"kind": "opd", ...}).

    decide(env) returns its action for the env's current observation. It is reset with the
    episode's seed whenever the env starts a new episode, as `quadplan run` resets it, so a
    Python loop with it flies the runner's episodes exactly.
    """

    def __init__(self, section):
        if not isinstance(section, dict):
            raise TypeError("Planner(section): a dict such as {'kind': 'opd', 'budget': 700}")
        self._core = _core.Planner(json.dumps(section))

    @classmethod
    def of_scenario(cls, scenario_path, overrides=None):
        """The scenario's own planner (its `planner:` section)."""
        planner = cls.__new__(cls)
        planner._core = _core.Planner.of_scenario(os.fspath(scenario_path),
                                                  _override_list(overrides))
        return planner

    def decide(self, env):
        return self._core.decide(_open(getattr(env, "unwrapped", env)._core, "decide(env)"))

    def reset(self, seed):
        """Resets it with this seed instead of the episode's (mcts draws its rollouts from it)."""
        self._core.reset(_seed(seed))


def run(scenario_path, overrides=None, episodes=None, seed=None, threads=1, trajectories=False):
    """Runs the scenario's episodes with its planner, as `quadplan run` does, and returns
    summary.json's fields as a dict, with "episode_results": episodes.jsonl's lines (each with its
    "trajectory", an array of TRAJECTORY_COLUMNS, when `trajectories`). Writes nothing."""
    text = _core.run(os.fspath(scenario_path), _override_list(overrides), episodes,
                     None if seed is None else _seed(seed), int(threads), bool(trajectories))
    summary = json.loads(text)
    if trajectories:
        for episode in summary["episode_results"]:
            episode["trajectory"] = np.array(episode["trajectory"], dtype=np.float64)
    return summary


def bench(scenario_path, overrides=None, episodes=None, threads=1):
    """Runs every planner of the scenario's `compare:` list on the same episodes, as
    `quadplan bench` does (without --sweep), and returns bench.json's fields. Writes nothing."""
    return json.loads(_core.bench(os.fspath(scenario_path), _override_list(overrides), episodes,
                                  int(threads)))


def make(env_id, **kwargs):
    """gymnasium.make for the ids in REGISTERED, when gymnasium is absent."""
    if env_id not in REGISTERED:
        raise ValueError(f"unknown id {env_id!r}; known: {', '.join(REGISTERED)}")
    return Env(REGISTERED[env_id], **kwargs)


if gymnasium is not None:
    for _id, _path in REGISTERED.items():
        if _id not in gymnasium.registry:
            gymnasium.register(id=_id, entry_point="quadplan:Env",
                               kwargs={"scenario_path": _path})
