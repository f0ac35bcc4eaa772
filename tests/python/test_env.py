"""quadplan.Env (python/gym_env.cpp): the Gymnasium API, and the runner's episodes bit for bit."""

import unittest

import numpy as np

import quadplan
import support


def fly(env, planner, seed):
    """One episode with the planner; returns the runner's record of it, rebuilt from Python."""
    obs, info = env.reset(seed=seed)
    record = {"hash": support.TrajectoryHash(), "steps": 0, "return": 0.0, "positions": [],
              "seed": info["seed"]}
    diagonal = np.linalg.norm(np.subtract(*reversed(env._core.bounds)))
    record["min_clearance"] = min(info["clearance"], diagonal)
    n = env._core.spheres

    def keep(state, time, action):
        record["hash"].add_row(time, state[0:3], state[3:6], action)
        record["hash"].add_centres(state[9:].reshape(n, 7)[:, 0:3])
        record["positions"].append(state[0:6].copy())

    state, time = obs.copy(), info["time"]
    while True:
        action = planner.decide(env)
        obs, reward, terminated, truncated, info = env.step(action)
        keep(state, time, action)
        state, time = obs.copy(), info["time"]
        record["steps"] += 1
        record["return"] += reward
        record["min_clearance"] = min(record["min_clearance"], info["min_clearance"], diagonal)
        if terminated or truncated:
            keep(state, time, -1)
            record["outcome"] = info["outcome"]
            return record


class EnvApiTest(unittest.TestCase):
    def test_spaces_dtypes_and_info(self):
        env = quadplan.Env(support.data("tiny.yaml"))
        self.assertEqual(env.observation_space.shape, (6 + 26,))
        self.assertEqual(env.observation_space.dtype, np.float32)
        self.assertEqual(env.action_space.n, 7)
        obs, info = env.reset(seed=5)
        self.assertEqual(obs.shape, (32,))
        self.assertEqual(obs.dtype, np.float32)
        self.assertTrue(env.observation_space.contains(obs))
        self.assertEqual(set(info), {"outcome", "clearance", "min_clearance", "time", "step",
                                     "seed"})
        self.assertEqual((info["outcome"], info["step"], info["time"], info["seed"]),
                         ("running", 0, 0.0, 5))
        obs, reward, terminated, truncated, info = env.step(np.int64(1))
        self.assertIsInstance(reward, float)
        self.assertTrue(0.0 <= reward <= 1.0)
        self.assertIsInstance(terminated, bool)
        self.assertIsInstance(truncated, bool)
        self.assertAlmostEqual(info["time"], 0.2)
        self.assertEqual(info["step"], 1)

    def test_state_observation(self):
        env = quadplan.Env(support.data("tiny.yaml"), obs_type="state")
        obs, _ = env.reset(seed=1)
        self.assertEqual(obs.shape, (9 + 7 * 3,))
        self.assertEqual(obs.dtype, np.float64)
        np.testing.assert_array_equal(obs[0:3], [-5, -5, 2])  # the start
        np.testing.assert_array_equal(obs[6:9], [5, 5, 5])  # the goal
        self.assertTrue(np.all(obs[9:].reshape(3, 7)[:, 6] >= 0.5))  # radii in [0.5, 1]

    def test_observations_are_copies_unless_asked(self):
        # Issue 26, item 2: wrappers that keep an observation (SB3's terminal_observation,
        # FrameStack) must not see a later one in it.
        env = quadplan.Env(support.data("tiny.yaml"))
        first, _ = env.reset(seed=2)
        kept = first.copy()
        second, *_ = env.step(1)
        self.assertTrue(first.flags.writeable)
        self.assertFalse(np.shares_memory(first, second))
        np.testing.assert_array_equal(first, kept)
        self.assertFalse(np.array_equal(first, second))
        views = quadplan.Env(support.data("tiny.yaml"), copy_obs=False)
        first, _ = views.reset(seed=2)
        self.assertFalse(first.flags.writeable)
        second, *_ = views.step(1)
        self.assertTrue(np.shares_memory(first, second))  # the opt-in: one C++ buffer
        with self.assertRaises(ValueError):
            first[0] = 1.0

    def test_time_limit_truncates_then_step_is_refused(self):
        env = quadplan.Env(support.data("tiny.yaml"))
        env.reset(seed=3)
        for k in range(20):
            _, _, terminated, truncated, info = env.step(0)  # hover: never reaches the goal
        self.assertEqual((terminated, truncated, info["outcome"]), (False, True, "time_limit"))
        with self.assertRaisesRegex(quadplan.InputError, r"after the episode ended \(time_limit"):
            env.step(0)
        with self.assertRaisesRegex(quadplan.InputError, r"action = 7: must be in \[0, 7\)"):
            env.reset()
            env.step(7)

    def test_same_seed_same_episode(self):
        env = quadplan.Env(support.scenario("moving.yaml"), obs_type="state")
        rng = np.random.default_rng(0)
        actions = rng.integers(0, 7, 30)
        runs = []
        for _ in range(2):
            obs, _ = env.reset(seed=123)
            states = [obs.copy()]
            for a in actions:
                obs, _, terminated, truncated, _ = env.step(a)
                states.append(obs.copy())
                if terminated or truncated:
                    break
            runs.append(np.array(states))
        np.testing.assert_array_equal(runs[0], runs[1])

    def test_render_mode_none_renders_nothing(self):
        env = quadplan.Env(support.data("tiny.yaml"))
        env.reset()
        self.assertIsNone(env.render())
        with self.assertRaises(ValueError):
            quadplan.Env(support.data("tiny.yaml"), render_mode="human")


class EnvArgumentsTest(unittest.TestCase):
    """Arguments are checked, never truncated or wrapped (issue 23, item 17)."""

    def test_fractional_actions_are_refused(self):
        env = quadplan.Env(support.data("tiny.yaml"))
        env.reset(seed=1)
        for bad in (1.9, -0.5, 6.99, float("nan"), np.float32(2.5)):
            with self.subTest(action=bad):
                with self.assertRaisesRegex(ValueError, r"^action = .*: must be a whole number"):
                    env.step(bad)
        self.assertEqual(env._core.episode_seed, 1)
        _, _, _, _, info = env.step(2.0)  # a whole number is that action
        self.assertEqual(info["step"], 1)

    def test_out_of_range_and_wrong_types(self):
        env = quadplan.Env(support.data("tiny.yaml"))
        env.reset(seed=1)
        for bad in (2 ** 31, -1, 7, 2 ** 64):
            with self.subTest(action=bad):
                with self.assertRaisesRegex(quadplan.InputError,
                                            rf"^action = {bad}: must be in \[0, 7\)"):
                    env.step(bad)
        with self.assertRaisesRegex(TypeError, r"^action = 'a': expected an integer"):
            env.step("a")
        for good in (np.int64(3), np.uint8(3), np.array(3), 3):
            self.assertEqual(env.step(good)[4]["step"] > 0, True)

    def test_seeds_are_unsigned_64_bit(self):
        env = quadplan.Env(support.data("tiny.yaml"))
        for bad in (-1, 2 ** 64, 1.5):
            with self.subTest(seed=bad):
                with self.assertRaisesRegex(ValueError, r"^seed = .*(\[0, 2\*\*64 - 1\])"):
                    env.reset(seed=bad)
        with self.assertRaisesRegex(TypeError, r"^seed = 'x': expected an integer"):
            env.reset(seed="x")
        self.assertEqual(env.reset(seed=2 ** 64 - 1)[1]["seed"], 2 ** 64 - 1)
        self.assertEqual(env.reset(seed=np.uint64(5))[1]["seed"], 5)

    def test_the_env_stays_usable_after_close(self):
        # Issue 26, item 3: SB3's check_env resets after close().
        env = quadplan.Env(support.data("tiny.yaml"), render_mode="rgb_array",
                           render_size=(32, 32))
        env.reset(seed=1)
        self.assertEqual(env.render().shape, (32, 32, 3))
        env.close()
        env.close()
        _, info = env.reset(seed=1)
        self.assertEqual(info["seed"], 1)
        env.step(0)
        self.assertEqual(env.render().shape, (32, 32, 3))
        self.assertIn("tiny", repr(env))

    def test_gamma_is_checked(self):
        for bad in (1.0, -0.1, float("nan")):
            with self.subTest(gamma=bad):
                with self.assertRaisesRegex(quadplan.InputError, r"^gamma: must be in \[0, 1\)"):
                    quadplan.Env(support.data("tiny.yaml"), gamma=bad)


class EnvSeedsTest(unittest.TestCase):
    def test_unseeded_envs_differ(self):
        # Issue 26, item 6: three fresh envs used to fly the same first episode.
        seeds = {int(quadplan.Env(support.data("tiny.yaml")).reset()[1]["seed"]) for _ in range(3)}
        self.assertEqual(len(seeds), 3)

    def test_seed_info_is_unsigned_64_bit(self):
        # Issue 26, item 1: gymnasium's vector envs gather infos into arrays of the value's type.
        _, info = quadplan.Env(support.data("tiny.yaml")).reset(seed=2 ** 64 - 1)
        self.assertIsInstance(info["seed"], np.uint64)
        self.assertEqual(np.array([info["seed"]]).dtype, np.uint64)

    def test_pickles_as_its_arguments(self):
        import pickle
        env = quadplan.Env(support.data("tiny.yaml"), obs_type="state", gamma=0.9,
                           overrides={"task.max_steps": 7})
        copy = pickle.loads(pickle.dumps(env))
        self.assertEqual((copy.obs_type, copy.gamma, copy.max_steps), ("state", 0.9, 7))
        np.testing.assert_array_equal(copy.reset(seed=4)[0], env.reset(seed=4)[0])


class RewardTest(unittest.TestCase):
    """Issue 26, item 4: reaching the goal is worth more than hovering near it, as in the task
    `quadplan train` learns (the goal absorbing, worth 1 / (1 - gamma) once reached)."""

    @staticmethod
    def returns(actions, gamma):
        env = quadplan.Env(support.data("straight.yaml"), gamma=gamma)
        env.reset(seed=1)
        discounted, plain, k = 0.0, 0.0, 0
        while True:
            _, reward, terminated, truncated, info = env.step(actions(k))
            discounted += gamma ** k * reward
            plain += reward
            k += 1
            if terminated or truncated:
                return discounted, plain, info["outcome"]

    def test_reaching_beats_hovering_short_of_the_goal(self):
        for gamma in (0.9, 0.95, 0.99):
            with self.subTest(gamma=gamma):
                reach = self.returns(lambda k: 1, gamma)  # +x: straight at the goal
                # +x for a while, then hover (action 0) near the goal until the time limit.
                hover = self.returns(lambda k: 1 if k < 3 else 0, gamma)
                self.assertEqual((reach[2], hover[2]), ("reached", "time_limit"))
                self.assertGreater(reach[0], hover[0])
                self.assertGreater(reach[1], hover[1])

    def test_the_goal_value_is_the_trainers(self):
        env = quadplan.Env(support.data("straight.yaml"), gamma=0.95)
        plain = quadplan.Env(support.data("straight.yaml"), gamma=0.0)
        for e in (env, plain):
            e.reset(seed=1)
        while True:
            _, r, terminated, _, info = env.step(1)
            _, r0, *_ = plain.step(1)
            if terminated:
                break
            self.assertEqual(r, r0)
        self.assertEqual(info["outcome"], "reached")
        self.assertAlmostEqual(r - r0, 0.95 / (1 - 0.95))


class RunnerEpisodesTest(unittest.TestCase):
    """A Python loop with the scenario's planner flies `quadplan run`'s episodes exactly."""

    def check_scenario(self, path, *args, overrides=None):
        lines, _ = support.run_folder(path, *args)
        recorded = quadplan.run(path, overrides=overrides, episodes=len(lines), threads=2,
                                trajectories=True)["episode_results"]
        # gamma 0: no goal value added, the rewards are the runner's.
        env = quadplan.Env(path, overrides=overrides, obs_type="state", gamma=0.0)
        planner = quadplan.Planner.of_scenario(path, overrides=overrides)
        for line, run in zip(lines, recorded):
            with self.subTest(episode=line["index"]):
                mine = fly(env, planner, line["seed"])
                self.assertEqual(mine["seed"], line["seed"])
                self.assertEqual(mine["outcome"], line["outcome"])
                self.assertEqual(mine["steps"], line["steps"])
                self.assertEqual(mine["return"], line["return"])  # exact: JSON keeps every bit
                self.assertEqual(mine["min_clearance"], line["min_clearance"])
                self.assertEqual(mine["hash"].hex(), line["trajectory_hash"])
                np.testing.assert_array_equal(np.array(mine["positions"]),
                                              run["trajectory"][:, 1:7])

    def test_moving_obstacles_with_uniform(self):
        self.check_scenario(support.scenario("moving.yaml"), "--episodes", "4")

    def test_opd_with_episode_seeds_from_another_scenario_seed(self):
        self.check_scenario(support.scenario("paper.yaml"), "--episodes", "3", "--seed", "11",
                            "--set", "planner={kind: opd, budget: 300}",
                            overrides={"planner": {"kind": "opd", "budget": 300}, "seed": 11})

    def test_mcts_reset_with_each_episode_seed(self):
        # mcts draws its rollouts from the planner seed: a planner not reset as the runner resets
        # it flies other episodes.
        mcts = {"kind": "mcts", "budget": 200, "rollout": "random"}
        self.check_scenario(support.scenario("paper.yaml"), "--episodes", "3", "--set",
                            "planner={kind: mcts, budget: 200, rollout: random}",
                            overrides={"planner": mcts})

    def test_seedless_resets_fly_the_scenario_episodes_in_order(self):
        lines, _ = support.run_folder(support.data("tiny.yaml"))
        env = quadplan.Env(support.data("tiny.yaml"), scenario_episodes=True)
        seeds = [env.reset()[1]["seed"] for _ in lines]
        self.assertEqual(seeds, [line["seed"] for line in lines])


if __name__ == "__main__":
    unittest.main()
