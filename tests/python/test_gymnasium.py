"""quadplan under the real Gymnasium (the pinned version of python/requirements.txt, in the venv
tools/install-deps makes): its env checker, registry, vector envs and wrappers. Each test names
the problem of issue 26 that it failed on before the fix."""

import os
import pickle
import subprocess
import sys
import unittest
import warnings

import gymnasium
import numpy as np
from gymnasium.utils.env_checker import check_env

import quadplan
import support

TINY = support.data("tiny.yaml")  # 20 decisions, then the time limit


def lone_envs_next_step(n, seeds, actions_per_step):
    """What gymnasium's next-step autoreset should give over n lone Envs: per step the rows, the
    rewards and the dones; the ending step returns the last observation, the next resets."""
    envs = [quadplan.Env(TINY) for _ in range(n)]
    rows = [np.array([e.reset(seed=s)[0] for e, s in zip(envs, seeds)])]
    ended = [False] * n
    out = []
    for actions in actions_per_step:
        step_rows, rewards, dones = [], [], []
        for i, (env, a) in enumerate(zip(envs, actions)):
            if ended[i]:
                obs, _ = env.reset()
                reward, done = 0.0, False
            else:
                obs, reward, term, trunc, _ = env.step(a)
                done = term or trunc
            ended[i] = done
            step_rows.append(obs)
            rewards.append(reward)
            dones.append(done)
        out.append((np.array(step_rows), rewards, dones))
    return rows[0], out


class RegistryTest(unittest.TestCase):
    def test_registered_ids_check_and_know_their_time_limit(self):
        for env_id, path in quadplan.REGISTERED.items():
            with self.subTest(env_id=env_id):
                spec = gymnasium.spec(env_id)
                self.assertEqual(spec.max_episode_steps, quadplan.Env(path).max_steps)
                env = gymnasium.make(env_id)
                self.assertIsInstance(env.unwrapped, quadplan.Env)
                with warnings.catch_warnings():
                    warnings.simplefilter("error")  # the checker's warnings fail the test,
                    # but this one: the velocity features have no hard bound (declared
                    # infinite, honestly, rather than a guess that a collision could break).
                    warnings.filterwarnings("ignore", "(?s).*Box observation space m.*infinity")
                    check_env(env.unwrapped, skip_render_check=False)

    def test_continuous_actions_check(self):
        env = quadplan.Env(quadplan.REGISTERED["quadplan/Moving-v0"],
                           overrides={"task.actions": "continuous"})
        self.assertIsInstance(env.action_space, gymnasium.spaces.Box)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            warnings.filterwarnings("ignore", "(?s).*Box observation space m.*infinity")
            check_env(env, skip_render_check=True)

    def test_make_with_the_module_prefix_imports_it(self):
        # Gymnasium 1.x loads no plugins: "module:id" imports the module, then makes the id.
        code = ("import gymnasium; env = gymnasium.make('quadplan:quadplan/Paper-v0'); "
                "print(type(env.unwrapped).__name__)")
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        self.assertEqual((p.returncode, p.stdout.strip()), (0, "Env"), p.stderr)

    def test_make_vec_gives_the_cpp_vector_env(self):
        venv = gymnasium.make_vec("quadplan/Paper-v0", num_envs=3)
        self.assertIsInstance(venv, quadplan.VectorEnv)
        self.assertEqual(venv.get_attr("max_steps"), (gymnasium.spec("quadplan/Paper-v0")
                                                      .max_episode_steps,) * 3)
        obs, _ = venv.reset(seed=1)
        self.assertEqual(obs.shape, (3, 32))
        sync = gymnasium.make_vec("quadplan/Paper-v0", num_envs=2, vectorization_mode="sync")
        self.assertEqual(sync.reset(seed=1)[0].shape, (2, 32))


class ArgumentsTest(unittest.TestCase):
    """Issue 26, item 7."""

    def test_bad_actions_and_seeds_are_clear_errors(self):
        env = gymnasium.make("quadplan/Paper-v0")
        env.reset(seed=1)
        with self.assertRaisesRegex(ValueError, r"action = 3\.7: must be a whole number"):
            env.step(3.7)
        with self.assertRaisesRegex(TypeError, r"action = '1': expected an integer"):
            env.step("1")
        with self.assertRaisesRegex(ValueError, r"seed = 18446744073709551616: must be in"):
            env.reset(seed=2 ** 64)

    def test_pickles_for_subprocesses(self):
        env = gymnasium.make("quadplan/Moving-v0")
        copy = pickle.loads(pickle.dumps(env))
        np.testing.assert_array_equal(copy.reset(seed=3)[0], env.reset(seed=3)[0])


class VectorTest(unittest.TestCase):
    def check_gymnasium_vector_env(self, make_vector):
        # Issue 26, item 1: an unseeded reset and the automatic resets used to overflow
        # gymnasium's int64 info arrays with seeds above 2**63.
        n, steps = 3, 45  # over two time limits of tiny.yaml
        venv = make_vector([lambda: quadplan.Env(TINY) for _ in range(n)])
        venv.reset()
        rng = np.random.default_rng(5)
        actions = [rng.integers(0, 7, n) for _ in range(steps)]
        for a in actions:
            venv.step(a)
        self.assertEqual(venv.reset()[1]["seed"].dtype, np.uint64)
        # Seeded: the rows equal lone Envs' under next-step autoreset, final observations
        # included (issue 26, item 2: they were a later episode's).
        seeds = [2 ** 63 + 5, 7, 2 ** 64 - 1]
        first, expected = lone_envs_next_step(n, seeds, actions)
        obs, _ = venv.reset(seed=seeds)
        np.testing.assert_array_equal(obs, first)
        ends = 0
        for k, (a, (rows, rewards, dones)) in enumerate(zip(actions, expected)):
            obs, reward, terminated, truncated, _ = venv.step(a)
            np.testing.assert_array_equal(obs, rows, err_msg=f"step {k}")
            np.testing.assert_array_equal(reward, rewards)
            np.testing.assert_array_equal(terminated | truncated, dones)
            ends += sum(dones)
        self.assertGreaterEqual(ends, 2 * n)
        venv.close()

    def test_sync_vector_env(self):
        self.check_gymnasium_vector_env(gymnasium.vector.SyncVectorEnv)

    def test_async_vector_env(self):
        self.check_gymnasium_vector_env(gymnasium.vector.AsyncVectorEnv)

    def test_quadplan_vector_env_equals_lone_envs(self):
        n, steps = 3, 45
        venv = quadplan.VectorEnv(TINY, num_envs=n, threads=2)
        self.assertIsInstance(venv, gymnasium.vector.VectorEnv)
        rng = np.random.default_rng(5)
        actions = [rng.integers(0, 7, n) for _ in range(steps)]
        seeds = [11, 12, 13]  # VectorEnv's reset(seed=11) starts env i at 11 + i
        first, expected = lone_envs_next_step(n, seeds, actions)
        np.testing.assert_array_equal(venv.reset(seed=11)[0], first)
        for k, (a, (rows, rewards, dones)) in enumerate(zip(actions, expected)):
            obs, reward, terminated, truncated, _ = venv.step(a)
            np.testing.assert_array_equal(obs, rows, err_msg=f"step {k}")
            np.testing.assert_array_equal(reward, rewards)
            np.testing.assert_array_equal(terminated | truncated, dones)

    def test_wrappers_over_the_vector_env(self):
        # Issue 26, item 5: RecordEpisodeStatistics failed on broadcasting, vector
        # FlattenObservation on read-only arrays.
        from gymnasium.wrappers.vector import FlattenObservation, RecordEpisodeStatistics
        venv = RecordEpisodeStatistics(FlattenObservation(quadplan.VectorEnv(TINY, num_envs=2)))
        venv.reset(seed=1)
        episodes = []
        for _ in range(25):
            _, _, _, _, info = venv.step(np.zeros(2, np.int64))  # hover to the time limit
            if "episode" in info:
                episodes.append(info["episode"]["l"][info["_episode"]])
        self.assertEqual([list(e) for e in episodes], [[20, 20]])

    def test_frame_stack_keeps_distinct_frames(self):
        # Issue 26, item 2: FrameStack's four frames were one buffer.
        env = gymnasium.wrappers.FrameStackObservation(gymnasium.make("quadplan/Paper-v0"), 4)
        env.reset(seed=2)
        for _ in range(3):
            obs, *_ = env.step(1)
        self.assertEqual(obs.shape, (4, 32))
        self.assertEqual(len({row.tobytes() for row in obs}), 4)


if __name__ == "__main__":
    unittest.main()
