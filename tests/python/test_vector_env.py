"""quadplan.VectorEnv (python/vector_env.cpp): N envs on C++ threads equal N single Envs."""

import unittest

import numpy as np

import quadplan
import support

SCENARIO = support.scenario("moving.yaml")


class SingleEnvs:
    """N Envs with the VectorEnv's rules written out in Python, in either autoreset mode."""

    def __init__(self, n, obs_type, mode):
        self.envs = [quadplan.Env(SCENARIO, obs_type=obs_type) for _ in range(n)]
        self.mode = mode
        self.ended = [False] * n

    def reset(self, seed):
        self.ended = [False] * len(self.envs)
        return np.array([e.reset(seed=seed + i)[0] for i, e in enumerate(self.envs)])

    def step(self, actions):
        rows, final, final_outcomes = [], {}, {}
        rewards, terminated, truncated, outcomes = [], [], [], []
        for i, (env, action) in enumerate(zip(self.envs, actions)):
            if self.ended[i]:  # next-step: this step only resets
                obs, info = env.reset()
                reward, term, trunc = 0.0, False, False
            else:
                obs, reward, term, trunc, info = env.step(action)
            self.ended[i] = term or trunc
            if self.ended[i] and self.mode == "same_step":
                final[i], final_outcomes[i] = obs, info["outcome"]
                obs, info = env.reset()
                self.ended[i] = False
            rows.append(obs)
            rewards.append(reward)
            terminated.append(term)
            truncated.append(trunc)
            outcomes.append(info["outcome"])
        return np.array(rows), rewards, terminated, truncated, outcomes, final, final_outcomes


class VectorEnvTest(unittest.TestCase):
    def test_shapes_and_dtypes(self):
        venv = quadplan.VectorEnv(SCENARIO, num_envs=4, threads=2)
        self.assertEqual(venv.observation_space.shape, (4, 32))
        self.assertEqual(venv.single_observation_space.shape, (32,))
        self.assertEqual(venv.single_action_space.n, 7)
        obs, info = venv.reset(seed=1)
        self.assertEqual((obs.shape, obs.dtype), ((4, 32), np.float32))
        self.assertEqual(list(info["seed"]), [1, 2, 3, 4])
        obs, rewards, terminated, truncated, info = venv.step(np.zeros(4, np.int64))
        self.assertEqual((rewards.shape, rewards.dtype), ((4,), np.float64))
        self.assertEqual((terminated.dtype, truncated.dtype), (np.bool_, np.bool_))
        self.assertEqual(list(info["outcome"]), ["running"] * 4)
        state = quadplan.VectorEnv(SCENARIO, num_envs=2, obs_type="state")
        self.assertEqual(state.reset()[0].dtype, np.float64)
        with self.assertRaisesRegex(quadplan.InputError, r"actions\[1\] = 9"):
            venv.step([0, 9, 0, 0])
        with self.assertRaisesRegex(quadplan.InputError, "expected 4, got 2"):
            venv.step([0, 0])
        for bad in ({"num_envs": 0}, {"num_envs": 5000}, {"num_envs": 2, "threads": 0}):
            with self.assertRaisesRegex(quadplan.InputError, r"must be in \[1, "):
                quadplan.VectorEnv(SCENARIO, **bad)

    def check_equals_single_envs(self, obs_type, mode):
        n, steps = 5, 150  # long enough for every env to end an episode and go on
        venv = quadplan.VectorEnv(SCENARIO, num_envs=n, threads=2, obs_type=obs_type,
                                  autoreset_mode=mode)
        singles = SingleEnvs(n, obs_type, mode)
        np.testing.assert_array_equal(venv.reset(seed=40)[0], singles.reset(40))
        rng = np.random.default_rng(7)
        ended = 0
        for k in range(steps):
            # Mostly +x, so that episodes end (out of the box, collisions) and restart.
            actions = rng.choice(7, n, p=[0.1, 0.4, 0.1, 0.1, 0.1, 0.1, 0.1])
            obs, rewards, terminated, truncated, info = venv.step(actions)
            s_obs, s_rewards, s_term, s_trunc, s_outcomes, s_final, s_final_outcomes = \
                singles.step(actions)
            np.testing.assert_array_equal(obs, s_obs, err_msg=f"step {k}")
            np.testing.assert_array_equal(rewards, s_rewards)
            np.testing.assert_array_equal(terminated, s_term)
            np.testing.assert_array_equal(truncated, s_trunc)
            self.assertEqual(list(info["outcome"]), s_outcomes)
            self.assertEqual("final_obs" in info, bool(s_final))
            for i, row in s_final.items():
                self.assertTrue(info["_final_obs"][i])
                self.assertTrue(info["_final_info"][i])
                np.testing.assert_array_equal(info["final_obs"][i], row)
                self.assertEqual(info["final_info"]["outcome"][i], s_final_outcomes[i])
            ended += int(np.sum(terminated | truncated))
        self.assertGreater(ended, n)

    def test_equals_single_envs_features_next_step(self):
        self.check_equals_single_envs("features", "next_step")

    def test_equals_single_envs_state_next_step(self):
        self.check_equals_single_envs("state", "next_step")

    def test_equals_single_envs_features_same_step(self):
        self.check_equals_single_envs("features", "same_step")

    def test_equals_single_envs_state_same_step(self):
        self.check_equals_single_envs("state", "same_step")

    def test_thread_count_does_not_change_results(self):
        results = []
        for threads in (1, 3):
            venv = quadplan.VectorEnv(SCENARIO, num_envs=6, threads=threads,
                                      scenario_episodes=True)
            obs, _ = venv.reset()
            rng = np.random.default_rng(3)
            rows = [obs.copy()]
            for _ in range(60):
                rows.append(venv.step(rng.integers(0, 7, 6))[0].copy())
            results.append(np.array(rows))
        np.testing.assert_array_equal(results[0], results[1])

    def test_bad_actions_name_the_index_and_value(self):
        venv = quadplan.VectorEnv(support.data("tiny.yaml"), num_envs=3)
        venv.reset(seed=1)
        with self.assertRaisesRegex(quadplan.InputError, r"^actions\[2\] = nan: must be a whole"):
            venv.step(np.array([0.0, 1.0, np.nan]))
        with self.assertRaisesRegex(quadplan.InputError, r"^actions\[1\] = 1\.5: must be a whole"):
            venv.step([0, 1.5, 0])
        with self.assertRaisesRegex(quadplan.InputError, r"^actions\[0\] = 18446744073709551615"):
            venv.step(np.array([2 ** 64 - 1, 0, 0], np.uint64))
        with self.assertRaisesRegex(quadplan.InputError, r"^actions\[1\] = 2147483648"):
            venv.step([0, 2 ** 31, 0])
        _, _, _, _, info = venv.step(np.array([1, 2, 3], np.int64))
        self.assertEqual(list(info["outcome"]), ["running"] * 3)

    def test_seeds_as_env_takes_them(self):
        venv = quadplan.VectorEnv(support.data("tiny.yaml"), num_envs=3)
        _, info = venv.reset(seed=2 ** 64 - 1)  # env i at seed + i, wrapping past 2**64 - 1
        self.assertEqual(list(info["seed"]), [2 ** 64 - 1, 0, 1])
        for bad in (-1, 2 ** 64, [0, -1, 2]):
            with self.subTest(seed=bad):
                with self.assertRaisesRegex(quadplan.InputError, r"^seed(\[1\])? = -?\d+: must be"):
                    venv.reset(seed=bad)
        venv.close()
        self.assertTrue(venv.closed)
        with self.assertRaisesRegex(RuntimeError, r"^step\(\) after close\(\)"):
            venv.step([0, 0, 0])

    def test_seedless_envs_share_out_the_scenario_episodes(self):
        run = quadplan.run(SCENARIO, episodes=6)
        venv = quadplan.VectorEnv(SCENARIO, num_envs=3, threads=2, scenario_episodes=True,
                                  autoreset_mode="same_step")
        _, info = venv.reset()
        self.assertEqual(list(info["seed"]), [e["seed"] for e in run["episode_results"][:3]])
        # Env i's next episode is the scenario's episode i + 3: end env 0's at once.
        while True:
            _, _, terminated, truncated, info = venv.step([6, 0, 0])  # -z: out of the box
            if terminated[0] or truncated[0]:
                break
        self.assertEqual(info["seed"][0], run["episode_results"][3]["seed"])
        self.assertEqual(info["final_info"]["seed"][0], run["episode_results"][0]["seed"])

    def test_unseeded_vector_envs_differ(self):
        # Issue 26, item 6: each fresh VectorEnv seeds itself from entropy.
        seeds = {int(quadplan.VectorEnv(SCENARIO, num_envs=2).reset()[1]["seed"][0])
                 for _ in range(3)}
        self.assertEqual(len(seeds), 3)

    def test_observations_are_copies_unless_asked(self):
        # Issue 26, item 2: a kept observation is not overwritten by the next step.
        venv = quadplan.VectorEnv(SCENARIO, num_envs=2)
        first, _ = venv.reset(seed=1)
        kept = first.copy()
        second = venv.step([1, 1])[0]
        self.assertTrue(first.flags.writeable)
        self.assertFalse(np.shares_memory(first, second))
        np.testing.assert_array_equal(first, kept)
        views = quadplan.VectorEnv(SCENARIO, num_envs=2, copy_obs=False)
        first, _ = views.reset(seed=1)
        self.assertFalse(first.flags.writeable)
        self.assertTrue(np.shares_memory(first, views.step([1, 1])[0]))

    def test_attributes_render_and_refusals(self):
        # Issue 26, item 5: call/get_attr/set_attr answer or refuse, never return None silently.
        venv = quadplan.VectorEnv(support.data("tiny.yaml"), num_envs=2, render_mode="rgb_array",
                                  render_size=(64, 48))
        venv.reset(seed=3)
        self.assertEqual(venv.get_attr("render_mode"), ("rgb_array", "rgb_array"))
        self.assertEqual(venv.get_attr("episode_seed"), (3, 4))
        self.assertEqual(venv.call("max_steps"), (20, 20))
        frames = venv.render()
        self.assertEqual([f.shape for f in frames], [(48, 64, 3)] * 2)
        self.assertEqual(len(venv.call("render")), 2)
        with self.assertRaisesRegex(AttributeError, "get_attr\\('nope'\\)"):
            venv.get_attr("nope")
        with self.assertRaisesRegex(AttributeError, "set_attr\\('gamma'\\)"):
            venv.set_attr("gamma", [0.5, 0.5])
        with self.assertRaisesRegex(ValueError, "autoreset_mode"):
            quadplan.VectorEnv(SCENARIO, num_envs=2, autoreset_mode="sometimes")


if __name__ == "__main__":
    unittest.main()
