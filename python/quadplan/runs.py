"""quadplan.run, quadplan.bench and quadplan.stress: the CLI's runner, comparison and failure
search from Python, with the scenario's planner or a planner of yours (an object with
decide(observation), or its class for one object per worker thread)."""

import inspect
import json
import os

import numpy as np

from . import _core, _override_list, _seed


def _planner_methods(planner):
    """(decide(obs, info), reset or None) of a planner object."""
    decide = getattr(planner, "decide", None)
    if not callable(decide):
        raise TypeError(f"planner: expected an object with decide(observation), got "
                        f"{type(planner).__name__}")
    try:
        takes_info = len(inspect.signature(decide).parameters) >= 2
    except (TypeError, ValueError):  # a builtin without a signature: observation only
        takes_info = False
    reset = getattr(planner, "reset", None)
    if reset is not None and not callable(reset):
        raise TypeError("planner.reset: expected a method reset(seed)")
    return (decide if takes_info else (lambda obs, info: decide(obs))), reset


def _python_planner(planner, obs_type):
    """(make, obs_type, name, one_object) for _core: make() gives a worker's (decide, reset).
    An object flies every episode itself (one thread); a class, or any callable without decide,
    makes one object per worker thread."""
    if isinstance(planner, type) or (callable(planner) and not hasattr(planner, "decide")):
        name = getattr(planner, "__qualname__", type(planner).__qualname__)
        return (lambda: _planner_methods(planner()), obs_type, name, False)
    methods = _planner_methods(planner)
    return (lambda: methods, obs_type, type(planner).__qualname__, True)


def run(scenario_path, overrides=None, episodes=None, seed=None, threads=1, trajectories=False,
        planner=None, obs_type="features", out=None, force=False):
    """Runs the scenario's episodes with its planner, as `quadplan run` does, and returns
    summary.json's fields as a dict, with "episode_results": episodes.jsonl's lines (each with its
    "trajectory", an array of TRAJECTORY_COLUMNS, when `trajectories`), and "out". With `out`,
    also the run folder `quadplan run --out` writes (complete or not at all; refused if it holds
    anything quadplan did not write, replaced only with force); else nothing is written.

    planner: instead of the scenario's, an object of yours with decide(observation) or
    decide(observation, info) returning an action, and optionally reset(seed), called before
    each episode with its seed: the episodes, seeds and records are the runner's. observation is
    what Env gives for `obs_type`; info has step, time (s) and seed. One object flies every
    episode in turn, so threads must be 1; give its class (or any function making one) instead
    and each worker thread makes its own (decide holds the GIL; the physics runs without it).
    summary "planner" says "python"."""
    python_planner = None if planner is None else _python_planner(planner, obs_type)
    text = _core.run(os.fspath(scenario_path), _override_list(overrides), episodes,
                     None if seed is None else _seed(seed), int(threads), bool(trajectories),
                     python_planner, None if out is None else os.fspath(out), bool(force))
    summary = json.loads(text)
    if trajectories:
        for episode in summary["episode_results"]:
            episode["trajectory"] = np.array(episode["trajectory"], dtype=np.float64)
    return summary


def bench(scenario_path, overrides=None, episodes=None, threads=1, planner=None,
          obs_type="features", out=None, force=False):
    """Runs every planner of the scenario's `compare:` list on the same episodes, as
    `quadplan bench` does (without --sweep), and returns bench.json's fields, with "out". The
    bench folder (a run folder per planner, table.md, index.html) is written to `out` when
    given (refused if it holds anything quadplan did not write, replaced only with force) and is
    otherwise left nowhere.

    planner: an object of yours, as for run(), flown on the same episodes as one more row of
    "planners" (label: its class, kind "python"); an object on one thread, a class on any."""
    python_planner = None if planner is None else _python_planner(planner, obs_type)
    return json.loads(_core.bench(os.fspath(scenario_path), _override_list(overrides), episodes,
                                  int(threads), python_planner,
                                  None if out is None else os.fspath(out), bool(force)))


def stress(scenario_path, overrides=None, method="random", episodes=1000, seed=None, threads=1,
           failure="collision,out_of_bounds", keep=20, shrink=False, params=None, label="",
           out=None, force=False, planner=None, obs_type="features"):
    """Searches for the episodes where the planner fails, as `quadplan stress` does, and returns
    summary.json's fields: the estimate of P(failure), and "failures", each with its
    "scenario" (the failure file's YAML text, which fails again under run()) and, with shrink,
    its "shrunk_scenario". The folder is written to `out` when given (refused if it holds
    anything quadplan did not write, replaced only with force) and is otherwise left nowhere.

    params: the method's parameters, {"key": value} or ["key=value"]; label: the compare: row
    to test. planner: an object of yours, as for run(), tested instead of the scenario's
    planner (an object on one thread, a class on any); the failure files name it {kind: python, class: ...} and
    fly again with run(file, planner=obj)."""
    python_planner = None if planner is None else _python_planner(planner, obs_type)
    if isinstance(params, dict):
        params = [f"{key}={value}" for key, value in params.items()]
    text = _core.stress(os.fspath(scenario_path), _override_list(overrides), str(method),
                        int(episodes), None if seed is None else _seed(seed), int(threads),
                        str(failure), int(keep), bool(shrink), list(params or []), str(label),
                        None if out is None else os.fspath(out), bool(force), python_planner)
    return json.loads(text)
