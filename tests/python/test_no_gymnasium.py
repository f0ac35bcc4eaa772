"""`import quadplan` without gymnasium (Debian's python3 alone, where it is not packaged): the
stand-in spaces and quadplan.make() for the ids. The other Python tests run with gymnasium."""

import importlib.util
import unittest

import numpy as np

import quadplan
import support


class WithoutGymnasiumTest(unittest.TestCase):
    def test_this_interpreter_has_no_gymnasium(self):
        self.assertIsNone(importlib.util.find_spec("gymnasium"))  # else this test tests nothing
        self.assertIsNone(quadplan.gymnasium)

    def test_env_and_vector_env_with_the_stand_in_spaces(self):
        env = quadplan.make("quadplan/Moving-v0")
        self.assertEqual(env.observation_space.shape, (32,))
        self.assertEqual(env.action_space.n, 7)
        obs, info = env.reset(seed=3)
        self.assertTrue(env.observation_space.contains(obs))
        self.assertEqual(info["seed"], 3)
        obs, reward, *_ = env.step(env.action_space.sample())
        self.assertEqual(obs.shape, (32,))
        venv = quadplan.VectorEnv(support.data("tiny.yaml"), num_envs=2, autoreset_mode="same_step")
        obs, info = venv.reset(seed=1)
        self.assertEqual(obs.shape, (2, 32))
        self.assertEqual(venv.metadata["autoreset_mode"], "same_step")
        venv.step(np.zeros(2, np.int64))
        with self.assertRaisesRegex(ValueError, "unknown id"):
            quadplan.make("quadplan/Nope-v0")


if __name__ == "__main__":
    unittest.main()
