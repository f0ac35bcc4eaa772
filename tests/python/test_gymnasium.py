"""The gymnasium branch of quadplan/__init__.py, against a stand-in package: gymnasium is not in
Debian 12 and cannot be installed here. The stand-in has only the names quadplan uses, with the
signatures of gymnasium 1.0, so this checks quadplan's calls, not gymnasium's behaviour."""

import os
import subprocess
import sys
import textwrap
import unittest

import support

STAND_IN = '''
import numpy as np
registry, calls = {}, []

def register(id, entry_point, kwargs):
    registry[id] = (entry_point, kwargs)

class Env:
    def reset(self, *, seed=None, options=None):
        calls.append(("reset", seed))
        self.np_random = np.random.default_rng(seed)

class spaces:
    class Box:
        def __init__(self, low, high, shape=None, dtype=np.float32):
            self.low, self.high, self.dtype = np.asarray(low), np.asarray(high), np.dtype(dtype)
            self.shape = self.low.shape if shape is None else tuple(shape)
    class Discrete:
        def __init__(self, n):
            self.n, self.shape = n, ()
    class MultiDiscrete:
        def __init__(self, nvec):
            self.nvec, self.shape = np.asarray(nvec), (len(nvec),)

class vector:
    class VectorEnv:
        pass
'''

CHECKS = '''
import gymnasium, numpy as np, quadplan
assert quadplan.gymnasium is gymnasium
assert set(gymnasium.registry) == {"quadplan/Paper-v0", "quadplan/Moving-v0"}, gymnasium.registry
entry, kwargs = gymnasium.registry["quadplan/Moving-v0"]
assert entry == "quadplan:Env" and kwargs["scenario_path"].endswith("scenarios/moving.yaml")
module, name = entry.split(":")
env = getattr(__import__(module), name)(**kwargs)
assert isinstance(env, gymnasium.Env)
assert isinstance(env.observation_space, gymnasium.spaces.Box)
assert env.observation_space.shape == (32,) and env.observation_space.dtype == np.float32
assert isinstance(env.action_space, gymnasium.spaces.Discrete) and env.action_space.n == 7
obs, info = env.reset(seed=3)
assert gymnasium.calls == [("reset", 3)] and info["seed"] == 3
venv = quadplan.VectorEnv(kwargs["scenario_path"], 4)
assert isinstance(venv, gymnasium.vector.VectorEnv)
assert isinstance(venv.action_space, gymnasium.spaces.MultiDiscrete)
assert venv.observation_space.shape == (4, 32)
print("ok")
'''


class GymnasiumBranchTest(unittest.TestCase):
    def test_spaces_subclasses_and_registration(self):
        folder = os.path.join(support.scratch(), "gymnasium")
        os.mkdir(folder)
        with open(os.path.join(folder, "__init__.py"), "w") as f:
            f.write(textwrap.dedent(STAND_IN))
        path = os.pathsep.join([os.path.dirname(folder), os.environ.get("PYTHONPATH", "")])
        p = subprocess.run([sys.executable, "-c", CHECKS], capture_output=True, text=True,
                           env=dict(os.environ, PYTHONPATH=path))
        self.assertEqual((p.returncode, p.stdout.strip()), (0, "ok"), p.stderr)


if __name__ == "__main__":
    unittest.main()
