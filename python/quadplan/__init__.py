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

__all__ = ["Env", "VectorEnv", "Planner", "run", "bench", "make", "register_envs", "InputError",
           "ACTIONS", "OUTCOMES", "REGISTERED", "TRAJECTORY_COLUMNS"]

# The shipped scenarios by Gymnasium id.
REGISTERED = {
    "quadplan/Paper-v0": os.path.join(_build.SCENARIOS, "paper.yaml"),
    "quadplan/Moving-v0": os.path.join(_build.SCENARIOS, "moving.yaml"),
}

# The columns of run(..., trajectories=True)'s arrays: one row per decision, the last one the
# final state (action -1, direction 0), as in a run folder's trajectory CSV; ax, ay, az is the
# acceleration direction flown (the action's own when discrete; action -1 when continuous).
TRAJECTORY_COLUMNS = ("time", "x", "y", "z", "vx", "vy", "vz", "action", "reward", "clearance",
                      "ax", "ay", "az")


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


def _actions(num_envs=None, continuous=False):
    if continuous:  # an acceleration direction, |a| <= 1 (a longer one is shortened to 1)
        shape = (3,) if num_envs is None else (num_envs, 3)
        return _box(-1.0, 1.0, shape, np.float32)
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


def _direction(value, name="action"):
    """An acceleration direction: 3 finite numbers, as float64."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape != (3,) or not np.isfinite(a).all():
        raise InputError(f"{name}: expected an acceleration direction of 3 finite numbers "
                         f"(task.actions is continuous), got {value!r}")
    return a


def _direction_array(actions, num_envs):
    """The directions as an (N, 3) float64 array, each checked as Env.step checks its action."""
    try:
        a = np.asarray(actions, dtype=np.float64)
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape != (num_envs, 3):
        raise InputError(f"actions: expected an ({num_envs}, 3) array of directions, got "
                         f"{getattr(a, 'shape', actions)!r}")
    bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
    if bad.size:
        raise InputError(f"actions[{int(bad[0])}]: a direction of finite numbers, got "
                         f"{a[int(bad[0])]}")
    return a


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


def _entropy_seed():
    """A seed from the operating system's entropy, as gymnasium seeds an unseeded env."""
    return int(np.random.SeedSequence().generate_state(1, np.uint64)[0])


class Env(_EnvBase):
    """One quadplan environment with Gymnasium's API.

    reset(seed=s) flies the episode whose seed is s: the runner's episode with `"seed": s` in
    episodes.jsonl, bit for bit; later seedless resets continue with the episodes seeded by
    (s, 1), (s, 2), ... A first reset without a seed starts that stream at a seed from the
    operating system's entropy (so unseeded envs differ), or with scenario_episodes=True at the
    scenario's own episodes in order, as `quadplan run` flies them. info["seed"] is the episode's
    seed (numpy.uint64).

    The observation is a new array at every step (copy_obs=True, a few hundred bytes); with
    copy_obs=False it is a read-only view of the C++ buffer that the next step() or reset()
    overwrites, for users who copy what they keep. obs_type "features" gives the learned
    planners' float32 features (6 + sensor.rays); "state" gives float64 position, velocity, goal
    and each sphere's centre, velocity and radius. The action is one of ACTIONS (Discrete(7)), or
    with the scenario's task.actions: continuous an acceleration direction a, Box(-1, 1, (3,)):
    the vehicle accelerates by beta * a, a longer than 1 shortened to length 1 (a Box cannot
    hold a ball, and its corners are sqrt(3) long).

    The reward is the task `quadplan train` learns: 1 / (1 + distance to the goal) per step while
    clear of the spheres by task.safety_distance (else 0), and on the step that reaches the goal
    gamma * (1 / (1 - gamma)) besides, the value of staying at the goal with reward 1 per step
    (the absorbing goal its trainer bootstraps): set gamma to your learner's discount. Reaching
    is then worth more than hovering near the goal for as long as the episode lasts.
    info: outcome (OUTCOMES: running, reached, collision, out_of_bounds, time_limit), clearance
    (m, at the end of the step), min_clearance (m, over its physics steps), time (s), step
    (decisions so far), seed (of the episode).

    close() frees the renderer; the env stays usable. An Env pickles as its constructor's
    arguments: the copy is a new env, not reset.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5}

    def __init__(self, scenario_path, overrides=None, render_mode=None, obs_type="features",
                 render_size=(640, 480), gamma=0.99, copy_obs=True, scenario_episodes=False):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: None or 'rgb_array', got {render_mode!r}")
        self._args = dict(scenario_path=os.fspath(scenario_path), overrides=overrides,
                          render_mode=render_mode, obs_type=obs_type,
                          render_size=tuple(render_size), gamma=gamma, copy_obs=copy_obs,
                          scenario_episodes=scenario_episodes)
        self._core = _core.Env(os.fspath(scenario_path), _override_list(overrides), obs_type,
                               render_mode is not None, float(gamma), bool(copy_obs))
        self._stream_chosen = bool(scenario_episodes)
        self.render_mode = render_mode
        self.render_size = tuple(render_size)
        self.obs_type = obs_type
        self.gamma = float(gamma)
        self.metadata = dict(Env.metadata, render_fps=self._core.decision_rate)
        low, high, dtype = _obs_bounds(self._core, obs_type)
        self.observation_space = _box(low, high, low.shape, dtype)
        self.action_space = _actions(continuous=self._core.continuous)

    def __getstate__(self):
        return self._args

    def __setstate__(self, args):
        self.__init__(**args)

    @property
    def name(self):
        return self._core.name

    @property
    def max_steps(self):
        """Decisions before the time limit (task.max_steps)."""
        return self._core.max_steps

    @property
    def episode_seed(self):
        return self._core.episode_seed

    def reset(self, *, seed=None, options=None):
        seed = None if seed is None else _seed(seed)
        if gymnasium is not None:
            super().reset(seed=seed)
        _check_options(options)
        if seed is None and not self._stream_chosen:
            seed = _entropy_seed()
        self._stream_chosen = True
        return self._core.reset(seed)

    def step(self, action):
        if self._core.continuous:
            return self._core.step_direction(_direction(action))
        return self._core.step(_action(action))

    def render(self):
        """The scene as `quadplan render` draws the episode's last decision: (H, W, 3) uint8."""
        if self.render_mode is None:
            return None
        return self._core.render(*self.render_size)

    def close(self):
        self._core.close()

    def __repr__(self):
        return f"quadplan.Env({self._core.name}, obs={self.obs_type})"


_VectorBase = gymnasium.vector.VectorEnv if gymnasium is not None else object
_AUTORESET_MODES = ("next_step", "same_step")


def _autoreset_name(mode):
    """'next_step' or 'same_step' from that text or gymnasium's AutoresetMode (>= 1.1)."""
    if gymnasium is not None and hasattr(gymnasium.vector, "AutoresetMode"):
        if isinstance(mode, gymnasium.vector.AutoresetMode):
            mode = {gymnasium.vector.AutoresetMode.NEXT_STEP: "next_step",
                    gymnasium.vector.AutoresetMode.SAME_STEP: "same_step"}.get(mode, mode.name)
    if mode not in _AUTORESET_MODES:
        raise ValueError(f"autoreset_mode: 'next_step' or 'same_step', got {mode!r}")
    return mode


def _autoreset_metadata(name):
    if gymnasium is not None and hasattr(gymnasium.vector, "AutoresetMode"):  # gymnasium >= 1.1
        return {"next_step": gymnasium.vector.AutoresetMode.NEXT_STEP,
                "same_step": gymnasium.vector.AutoresetMode.SAME_STEP}[name]
    return name


class VectorEnv(_VectorBase):
    """num_envs environments stepped in C++ on `threads` threads, the GIL released: a
    gymnasium.vector.VectorEnv.

    Arrays have a first axis of num_envs; infos are dicts of arrays with their "_key" masks, as
    gymnasium's own vector envs give them. autoreset_mode says when an ended episode is reset:
    "next_step" (gymnasium's default): the ending step returns its last observation and the next
    step resets that env (its action ignored, reward 0); "same_step": the ending step resets at
    once and returns the new episode's first observation, the ended one's last in
    info["final_obs"] and its info in info["final_info"] where info["_final_obs"] is True. The
    top-level info is always that of the episode in the returned observation.
    Seeds as in Env: reset(seed=s) starts env i at seed s + i (or seed[i] for a list), a first
    reset without one at a seed from entropy; with scenario_episodes=True env i's seedless
    episodes are the scenario's episodes i, i + N, i + 2N, ...
    Rewards, gamma and copy_obs as in Env. get_attr and call know the names listed in
    PER_ENV_ATTRIBUTES; the sub-envs live in C++, so set_attr is refused.
    """

    spec = None  # set by gymnasium.make_vec
    PER_ENV_ATTRIBUTES = ("render_mode", "obs_type", "gamma", "metadata", "spec", "episode_seed",
                          "max_steps")

    def __init__(self, scenario_path, num_envs, threads=1, overrides=None, obs_type="features",
                 render_mode=None, render_size=(640, 480), gamma=0.99, copy_obs=True,
                 autoreset_mode="next_step", scenario_episodes=False, max_episode_steps=None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: None or 'rgb_array', got {render_mode!r}")
        mode = _autoreset_name(autoreset_mode)
        overrides = _override_list(overrides)
        if max_episode_steps is not None:  # from gymnasium.make_vec: the scenario's time limit
            steps = _whole(max_episode_steps, "max_episode_steps", 2 ** 31, "[0, 2**31)")
            overrides.append(f"task.max_steps={steps}")
        self._core = _core.VectorEnv(os.fspath(scenario_path), overrides,
                                     int(num_envs), int(threads), obs_type,
                                     render_mode is not None, float(gamma), bool(copy_obs), mode)
        self._stream_chosen = bool(scenario_episodes)
        self.closed = False
        self.num_envs = self._core.num_envs
        self.threads = self._core.threads
        self.obs_type = obs_type
        self.gamma = float(gamma)
        self.render_mode = render_mode
        self.render_size = tuple(render_size)
        self.autoreset_mode = mode
        self.metadata = {"autoreset_mode": _autoreset_metadata(mode),
                         "render_modes": ["rgb_array"], "render_fps": self._core.decision_rate}
        low, high, dtype = _obs_bounds(self._core, obs_type)
        self.single_observation_space = _box(low, high, low.shape, dtype)
        self.single_action_space = _actions(continuous=self._core.continuous)
        self.observation_space = _box(low, high, (self.num_envs,) + low.shape, dtype)
        self.action_space = _actions(self.num_envs, self._core.continuous)
        self._outcomes = np.array(OUTCOMES, dtype=object)
        self._all = np.ones(self.num_envs, dtype=bool)

    def reset(self, *, seed=None, options=None):
        core = _open(self._core, "reset()")
        _check_options(options)
        if seed is None and not self._stream_chosen:
            seed = _entropy_seed()
        self._stream_chosen = True
        if seed is None:
            seeds = []
        elif isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
        else:
            # Env i starts at seed + i, past 2**64 - 1 wrapping round to 0 as the seeds do.
            first = _seed(seed)
            seeds = [(first + i) % _SEED_END for i in range(self.num_envs)]
        if gymnasium is not None and seeds:
            self._np_random, self._np_random_seed = gymnasium.utils.seeding.np_random(seeds[0])
        core.reset(seeds)
        return core.obs(False), self._info()

    def step(self, actions):
        core = _open(self._core, "step()")
        if core.continuous:
            core.step_directions(_direction_array(actions, self.num_envs))
        else:
            core.step(_action_array(actions, self.num_envs))
        terminated, truncated = core.terminated(), core.truncated()
        info = self._info()
        done = terminated | truncated
        if self.autoreset_mode == "same_step" and done.any():
            final = core.obs(True)
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(done):
                final_obs[i] = final[i]
            info["final_obs"], info["_final_obs"] = final_obs, done
            final_info = {"outcome": self._outcomes[core.final_outcomes()],
                          "clearance": core.final_clearances(), "time": core.final_times(),
                          "seed": core.final_seeds()}
            for key in list(final_info):
                final_info["_" + key] = done
            info["final_info"], info["_final_info"] = final_info, done
        return core.obs(False), core.rewards(), terminated, truncated, info

    def _info(self):
        core = self._core
        info = {"outcome": self._outcomes[core.outcomes()], "clearance": core.clearances(),
                "time": core.times(), "seed": core.seeds()}
        for key in list(info):
            info["_" + key] = self._all
        return info

    def render(self):
        """Each env's scene, as Env.render draws it: a tuple of (H, W, 3) uint8 arrays."""
        core = _open(self._core, "render()")
        if self.render_mode is None:
            return None
        return tuple(core.render(i, *self.render_size) for i in range(self.num_envs))

    def get_attr(self, name):
        """A tuple of env i's `name`, for the names in PER_ENV_ATTRIBUTES."""
        core = _open(self._core, "get_attr()")
        if name == "episode_seed":
            return tuple(int(s) for s in core.seeds())
        if name == "max_steps":
            return (core.max_steps,) * self.num_envs
        if name in self.PER_ENV_ATTRIBUTES:
            return (getattr(self, name, None),) * self.num_envs
        raise AttributeError(f"quadplan.VectorEnv.get_attr({name!r}): the sub-envs are C++ "
                             f"environments with only {', '.join(self.PER_ENV_ATTRIBUTES)}")

    def call(self, name, *args, **kwargs):
        """get_attr's values, or for "render" each env's frame (callables are called)."""
        if name == "render" and not args and not kwargs:
            frames = self.render()
            return (None,) * self.num_envs if frames is None else frames
        if args or kwargs:
            raise AttributeError(f"quadplan.VectorEnv.call({name!r}, ...): its sub-envs have "
                                 "no methods taking arguments")
        return self.get_attr(name)

    def set_attr(self, name, values):
        raise AttributeError(f"quadplan.VectorEnv.set_attr({name!r}): the sub-envs are C++ "
                             "environments whose settings are fixed when the VectorEnv is made; "
                             "make a new one (overrides=...)")

    def close_extras(self, **kwargs):
        if self._core is not None:
            self._core.close()
        self._core = None

    def close(self, **kwargs):
        if getattr(self, "closed", True):
            return
        self.close_extras(**kwargs)
        self.closed = True

    def __del__(self):
        pass  # nothing to close that Python does not free itself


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


def make(env_id, **kwargs):
    """gymnasium.make for the ids in REGISTERED, when gymnasium is absent."""
    if env_id not in REGISTERED:
        raise ValueError(f"unknown id {env_id!r}; known: {', '.join(REGISTERED)}")
    return Env(REGISTERED[env_id], **kwargs)


def register_envs():
    """Registers REGISTERED with gymnasium (done at import; the entry point of the package's
    "gymnasium.envs" plugin group, which gymnasium 0.29 loads by itself; from 1.0 gymnasium loads
    no plugins: gymnasium.make("quadplan:quadplan/Paper-v0") imports quadplan first). Each id's
    max_episode_steps is its scenario's task.max_steps, where the env truncates by itself."""
    if gymnasium is None:
        return
    for env_id, path in REGISTERED.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point="quadplan:Env",
                               vector_entry_point="quadplan:VectorEnv",
                               kwargs={"scenario_path": path},
                               max_episode_steps=_core.max_steps(path))


register_envs()

from .runs import bench, run, stress  # noqa: E402 (they use the helpers above)
