"""quadplan under the real Stable-Baselines3 (pinned in python/requirements.txt, over Debian's
torch): its env checker, DummyVecEnv's terminal observations, the C++ VecEnv adapter, and a PPO
that must learn tests/data/straight.yaml. Each test names the problem of issue 26 it failed on."""

import unittest

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_checker import check_env
from stable_baselines3.common.vec_env import DummyVecEnv

import quadplan
import quadplan.sb3
import support

TINY = support.data("tiny.yaml")
STRAIGHT = support.data("straight.yaml")


def step_both(a, b, actions):
    """Steps two SB3 VecEnvs with the same actions; returns both results."""
    return a.step(actions), b.step(actions)


class CheckerTest(unittest.TestCase):
    def test_check_env_with_the_render_check(self):
        # Issue 26, item 3: close() destroyed the env, and the checker resets after it.
        for obs_type in ("features", "state"):
            with self.subTest(obs_type=obs_type):
                env = quadplan.Env(TINY, obs_type=obs_type, render_mode="rgb_array",
                                   render_size=(32, 32))
                check_env(env, warn=True, skip_render_check=False)

    def test_check_env_of_continuous_actions(self):
        env = quadplan.Env(TINY, overrides={"task.actions": "continuous"})
        check_env(env, warn=True)
        # PPO's Gaussian policy on the Box: its actions (clipped to the Box) fly, a batch of
        # envs through the adapter too.
        venv = quadplan.sb3.VecEnv(TINY, num_envs=2, overrides={"task.actions": "continuous"})
        model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=1,
                    device="cpu")
        model.learn(total_timesteps=128)
        action, _ = model.predict(env.reset(seed=1)[0])
        self.assertEqual(action.shape, (3,))
        env.step(action)


class TerminalObservationTest(unittest.TestCase):
    def test_dummy_vec_env_keeps_the_last_observation(self):
        # Issue 26, item 2: terminal_observation was the next episode's first observation.
        # The state: a new episode's spheres differ even where the vehicle's features do not.
        lone = quadplan.Env(TINY, obs_type="state")
        lone.reset(seed=3)
        for _ in range(20):
            last, *_ = lone.step(0)
        venv = DummyVecEnv([lambda: quadplan.Env(TINY, obs_type="state")])
        venv.seed(3)
        venv.reset()
        for _ in range(20):
            obs, _, dones, infos = venv.step(np.array([0]))
        self.assertTrue(dones[0])
        np.testing.assert_array_equal(infos[0]["terminal_observation"], last)
        self.assertTrue(infos[0]["TimeLimit.truncated"])
        self.assertFalse(np.array_equal(obs[0], last))


class AdapterTest(unittest.TestCase):
    def test_equals_dummy_vec_env(self):
        n = 3
        mine = quadplan.sb3.VecEnv(TINY, num_envs=n, threads=2)
        theirs = DummyVecEnv([lambda: quadplan.Env(TINY) for _ in range(n)])
        for venv in (mine, theirs):
            venv.seed(40)
        np.testing.assert_array_equal(mine.reset(), theirs.reset())
        rng = np.random.default_rng(2)
        ends = 0
        for k in range(45):
            actions = rng.integers(0, 7, n)
            (o1, r1, d1, i1), (o2, r2, d2, i2) = step_both(mine, theirs, actions)
            np.testing.assert_array_equal(o1, o2, err_msg=f"step {k}")
            np.testing.assert_array_equal(r1, r2)
            np.testing.assert_array_equal(d1, d2)
            for a, b in zip(i1, i2):
                self.assertEqual(a["outcome"], b["outcome"])
                self.assertEqual(a["seed"], b["seed"])
                if "terminal_observation" in b:
                    np.testing.assert_array_equal(a["terminal_observation"],
                                                  b["terminal_observation"])
                    self.assertEqual(a["TimeLimit.truncated"], b["TimeLimit.truncated"])
                    ends += 1
                else:
                    self.assertNotIn("terminal_observation", a)
        self.assertGreaterEqual(ends, n)
        self.assertEqual(mine.get_attr("render_mode"), [None] * n)
        self.assertEqual(mine.env_is_wrapped(object), [False] * n)
        mine.close()


class LearningTest(unittest.TestCase):
    """A test of learning, not of time: SB3's PPO on four C++ envs learns the straight task
    (stochastic policy) with this seed. Issue 26, item 4: the reward used to pay for hovering
    short of the goal, and PPO learned to hover. Defaults but two: rollouts of 256 steps per env
    (SB3's 2048 make 6 updates in 50k steps: 0.14 success there, tools/python-bench --ppo) and
    the env's discount for the learner's."""

    STEPS = 30_000  # measured: 0.96 success at 21.5k, 1.00 from 28.7k

    def test_ppo_learns_the_straight_task(self):
        torch.set_num_threads(1)
        venv = quadplan.sb3.VecEnv(STRAIGHT, num_envs=4, threads=2, gamma=0.95)
        model = PPO("MlpPolicy", venv, n_steps=256, gamma=0.95, seed=1, device="cpu")
        model.learn(total_timesteps=self.STEPS)
        env = quadplan.Env(STRAIGHT)
        reached = 0
        for episode in range(50):
            obs, _ = env.reset(seed=1000 + episode)
            while True:
                action, _ = model.predict(obs, deterministic=False)
                obs, _, terminated, truncated, info = env.step(action)
                if terminated or truncated:
                    reached += info["outcome"] == "reached"
                    break
        self.assertGreaterEqual(reached / 50, 0.9)


if __name__ == "__main__":
    unittest.main()
