"""quadplan.Planner, run, bench and errors (python/module.cpp)."""

import importlib.util
import json
import os
import sys
import tempfile
import unittest

import numpy as np

import quadplan
import support


def scenario_file(text):
    path = os.path.join(support.scratch(), "bad.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


class ErrorTest(unittest.TestCase):
    """Bad input raises InputError carrying exactly the line the command prints."""

    def assert_same_error(self, make, cli_args):
        status, _, stderr = support.quadplan(*cli_args, check=False)
        self.assertEqual(status, 2)
        with self.assertRaises(quadplan.InputError) as caught:
            make()
        self.assertEqual(str(caught.exception), stderr.strip())
        self.assertIsInstance(caught.exception, ValueError)

    def test_bad_field_in_file(self):
        path = scenario_file("name: bad\nworld:\n  physics_rate: -5\n")
        self.assert_same_error(lambda: quadplan.Env(path), ["validate", path])
        self.assert_same_error(lambda: quadplan.VectorEnv(path, 2), ["validate", path])
        self.assert_same_error(lambda: quadplan.run(path), ["run", path, "--quiet"])

    def test_nested_aliases_are_refused(self):
        # 12 levels of 10 aliases, about 600 bytes: 10^12 nodes written out (issue 23, item 3).
        lines = ["a0: &a0 [x]"] + [f"a{k}: &a{k} [" + ",".join([f"*a{k - 1}"] * 10) + "]"
                                   for k in range(1, 13)]
        path = scenario_file("\n".join(lines) + "\n")
        self.assert_same_error(lambda: quadplan.Env(path), ["validate", path])
        self.assert_same_error(lambda: quadplan.run(path), ["run", path, "--quiet"])
        with self.assertRaisesRegex(quadplan.InputError, r":8: with its aliases \(\*name\)"):
            quadplan.VectorEnv(path, 2)

    def test_typo_names_file_line_and_key(self):
        path = scenario_file("name: typo\nvehicle:\n  frcition: 0.3\n")
        self.assert_same_error(lambda: quadplan.Env(path), ["validate", path])

    def test_bad_override(self):
        path = support.scenario("default.yaml")
        self.assert_same_error(lambda: quadplan.Env(path, overrides={"planner.depth": -1}),
                               ["validate", path, "--set", "planner.depth=-1"])
        self.assert_same_error(lambda: quadplan.Env(path, overrides=["planner.depth=-1"]),
                               ["validate", path, "--set", "planner.depth=-1"])

    def test_bench_without_compare(self):
        path = support.data("tiny.yaml")
        self.assert_same_error(lambda: quadplan.bench(path), ["bench", path, "--quiet"])

    def test_missing_file(self):
        self.assert_same_error(lambda: quadplan.Env("no-such.yaml"), ["validate", "no-such.yaml"])

    def test_bad_planner_section(self):
        with self.assertRaisesRegex(quadplan.InputError, r"planner\.budget: must be"):
            quadplan.Planner({"kind": "opd", "budget": -1})
        with self.assertRaisesRegex(quadplan.InputError, r"planner\.buget: unknown key"):
            quadplan.Planner({"kind": "opd", "buget": 10})
        with self.assertRaisesRegex(quadplan.InputError, "obs_type"):
            quadplan.Env(support.data("tiny.yaml"), obs_type="pixels")


class PlannerTest(unittest.TestCase):
    def test_dict_section_acts_like_the_scenario_section(self):
        path = support.scenario("paper.yaml")
        env = quadplan.Env(path)
        mine = quadplan.Planner({"kind": "uniform", "depth": 3, "gamma": 0.9})
        theirs = quadplan.Planner.of_scenario(path)
        greedy = quadplan.Planner({"kind": "greedy"})
        env.reset(seed=4)
        differ = 0
        for _ in range(30):
            action = theirs.decide(env)
            self.assertEqual(mine.decide(env), action)
            differ += greedy.decide(env) != action
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                break
        self.assertGreater(differ, 0)  # the comparison can tell planners apart

    def test_map_planner_needs_an_env_with_the_map(self):
        env = quadplan.Env(support.data("tiny.yaml"))
        env.reset(seed=1)
        planner = quadplan.Planner({"kind": "uniform", "clearance": "map"})
        with self.assertRaisesRegex(quadplan.InputError, "distance map"):
            planner.decide(env)
        env = quadplan.Env(support.data("tiny.yaml"),
                           overrides={"planner": {"kind": "uniform", "clearance": "map"}})
        env.reset(seed=1)
        self.assertIn(planner.decide(env), range(7))

    @unittest.skipUnless(quadplan._build.LEARNING_MODULE, "built without QUADPLAN_LEARNING")
    def test_learned_planner(self):
        path = support.scenario("paper.yaml")
        model = os.path.join(support.SOURCE, "scenarios", "models", "dqn-mlp.pt")
        section = {"kind": "dqn", "model": model}
        # gamma 0: no goal value added, the rewards are the runner's.
        env = quadplan.Env(path, overrides={"planner": section}, gamma=0.0)
        planner = quadplan.Planner(section)
        lines, _ = support.run_folder(path, "--episodes", "1", "--set",
                                      "planner=" + json.dumps(section))
        _, info = env.reset(seed=lines[0]["seed"])
        steps, total = 0, 0.0
        while True:
            _, reward, terminated, truncated, info = env.step(planner.decide(env))
            steps, total = steps + 1, total + reward
            if terminated or truncated:
                break
        self.assertEqual((info["outcome"], steps, total),
                         (lines[0]["outcome"], lines[0]["steps"], lines[0]["return"]))


class RunBenchTest(unittest.TestCase):
    def test_run_returns_the_summary(self):
        path = support.scenario("default.yaml")
        lines, summary = support.run_folder(path, "--episodes", "4")
        mine = quadplan.run(path, episodes=4, threads=2)
        for key in ("episodes", "successes", "collisions", "timeouts", "out_of_bounds",
                    "success_fraction", "mean_steps", "mean_return", "mean_path_length_m",
                    "scenario", "planner", "seed"):
            self.assertEqual(mine[key], summary[key], key)
        self.assertEqual([e["trajectory_hash"] for e in mine["episode_results"]],
                         [e["trajectory_hash"] for e in lines])
        with_rows = quadplan.run(path, episodes=1, trajectories=True)["episode_results"][0]
        self.assertEqual(with_rows["trajectory"].shape,
                         (with_rows["steps"] + 1, len(quadplan.TRAJECTORY_COLUMNS)))
        self.assertEqual(quadplan.run(path, episodes=2, seed=9)["seed"], 9)

    def test_bench_runs_every_compared_planner(self):
        result = quadplan.bench(support.data("tiny-bench.yaml"), threads=2)
        self.assertEqual([p["label"] for p in result["planners"]],
                         ["hover", "greedy", "uniform2"])
        hover = result["planners"][0]
        self.assertEqual((hover["episodes"], hover["successes"]), (3, 0))
        self.assertEqual(result["planners"][2]["parameters"]["depth"], 2)

    def test_make_and_registration(self):
        env = quadplan.make("quadplan/Paper-v0")
        self.assertEqual(env.name, "paper")
        if quadplan.gymnasium is not None:
            self.assertIn("quadplan/Paper-v0", quadplan.gymnasium.registry)
        else:
            self.assertEqual(type(env.observation_space).__name__, "Box")
        with self.assertRaises(ValueError):
            quadplan.make("quadplan/Nope-v0")


class PluginTest(unittest.TestCase):
    """A planner of one's own (planners/include/quadplan/planner_plugin.h), run as the built-in
    kinds are: examples/plugin_hover.c flies exactly hover's trajectories, on threads too."""

    def test_plugin_hover_runs_as_hover(self):
        library = os.path.join(os.path.dirname(os.path.dirname(support.BINARY)), "examples",
                               "libquadplan_plugin_hover.so")
        self.assertTrue(os.path.exists(library), library)
        path = support.scenario("moving.yaml")
        runs = [quadplan.run(path, overrides={"planner": planner}, episodes=4, threads=2)
                for planner in ({"kind": "plugin", "library": library}, {"kind": "hover"})]
        hashes = [[e["trajectory_hash"] for e in run["episode_results"]] for run in runs]
        self.assertEqual(hashes[0], hashes[1])
        self.assertEqual(runs[0]["planner"], "plugin")


class PythonPlannerTest(unittest.TestCase):
    """quadplan.run(planner=obj): a planner object of one's own flies the runner's episodes."""

    class Hover:
        def __init__(self):
            self.seeds = []

        def reset(self, seed):
            self.seeds.append(seed)

        def decide(self, observation):
            return 0

    def test_a_python_hover_flies_what_hover_flies(self):
        path = support.scenario("moving.yaml")
        mine = self.Hover()
        python = quadplan.run(path, episodes=3, planner=mine)
        builtin = quadplan.run(path, episodes=3, overrides={"planner": {"kind": "hover"}})
        self.assertEqual([e["trajectory_hash"] for e in python["episode_results"]],
                         [e["trajectory_hash"] for e in builtin["episode_results"]])
        self.assertEqual(mine.seeds, [e["seed"] for e in builtin["episode_results"]])
        self.assertEqual((python["planner"], python["planner_config"]["class"]),
                         ("python", "PythonPlannerTest.Hover"))

    def test_observation_and_info_are_envs(self):
        path = support.data("tiny.yaml")
        seen = []

        def decide(observation, info):
            seen.append((observation.copy(), dict(info)))
            return 1

        planner = type("P", (), {"decide": staticmethod(decide)})()
        result = quadplan.run(path, episodes=1, planner=planner, obs_type="state")
        env = quadplan.Env(path, obs_type="state")
        obs, _ = env.reset(seed=result["episode_results"][0]["seed"])
        np.testing.assert_array_equal(seen[0][0], obs)
        self.assertEqual((seen[0][1]["step"], seen[1][1]["step"]), (0, 1))
        obs, *_ = env.step(1)
        np.testing.assert_array_equal(seen[1][0], obs)

    def test_bad_planners_are_clear_errors(self):
        path = support.data("tiny.yaml")
        for bad, message in ((9, r"returned 9: not an action"), ("a", r"returned 'a': expected"),
                             (1.5, r"returned 1\.5: expected")):
            with self.subTest(action=bad):
                planner = type("P", (), {"decide": lambda self, obs: self.value, "value": bad})()
                with self.assertRaisesRegex(quadplan.InputError, message):
                    quadplan.run(path, episodes=1, planner=planner)

        class Broken:
            def decide(self, observation):
                raise KeyError("mine")

        with self.assertRaises(KeyError):  # the planner's own exception, as raised
            quadplan.run(path, episodes=1, planner=Broken())
        with self.assertRaisesRegex(quadplan.InputError, "runs on one thread"):
            quadplan.run(path, episodes=2, threads=2, planner=self.Hover())
        with self.assertRaisesRegex(TypeError, "decide"):
            quadplan.run(path, episodes=1, planner=object())


class PythonPlannerStressTest(unittest.TestCase):
    """quadplan.stress and quadplan.bench with planner=obj: the search and the comparison of the
    CLI, on a planner of one's own."""

    def test_stress_of_a_python_hover_is_the_stress_of_hover(self):
        path = support.scenario("moving.yaml")
        args = dict(method="subset", episodes=150, keep=3)
        mine = quadplan.stress(path, planner=PythonPlannerTest.Hover(), **args)
        builtin = quadplan.stress(path, overrides={"planner": {"kind": "hover"}}, **args)
        self.assertEqual(mine["failure_probability"], builtin["failure_probability"])
        self.assertEqual([f["trajectory_hash"] for f in mine["failures"]],
                         [f["trajectory_hash"] for f in builtin["failures"]])
        self.assertGreater(len(mine["failures"]), 0)
        self.assertEqual(mine["planner"], {"kind": "python", "class": "PythonPlannerTest.Hover"})
        self.assertIsNone(mine["out"])
        failure = mine["failures"][0]
        self.assertTrue(failure["replays"])
        self.assertIsNone(failure["diverged_at_decision"])
        self.assertIn("planner:\n  kind: python\n  class: PythonPlannerTest.Hover\n",
                      failure["scenario"])

    def test_a_failure_file_flies_again_with_the_object_and_only_with_it(self):
        path = support.scenario("moving.yaml")
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "stress")
            result = quadplan.stress(path, method="random", episodes=40, keep=1, out=out,
                                     planner=PythonPlannerTest.Hover())
            self.assertEqual(result["out"], out)
            failure = result["failures"][0]
            file = os.path.join(out, failure["file"])
            again = quadplan.run(file, planner=PythonPlannerTest.Hover())
            self.assertEqual(again["episode_results"][0]["trajectory_hash"],
                             failure["trajectory_hash"])
            self.assertEqual(again["episode_results"][0]["outcome"], failure["outcome"])
            with self.assertRaisesRegex(quadplan.InputError, r"kind python: .*planner=YourPlanner"):
                quadplan.run(file)
            with self.assertRaisesRegex(quadplan.InputError, "not empty|exists|quadplan"):
                quadplan.stress(path, episodes=10, out=out, planner=PythonPlannerTest.Hover())

    def test_run_writes_the_clis_run_folder_when_asked(self):
        path = support.scenario("moving.yaml")
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "run")
            mine = quadplan.run(path, episodes=3, planner=PythonPlannerTest.Hover(), out=out)
            self.assertEqual(mine["out"], out)
            with open(os.path.join(out, "summary.json")) as f:
                summary = json.load(f)
            self.assertEqual(summary["planner_config"],
                             {"kind": "python", "class": "PythonPlannerTest.Hover"})
            with open(os.path.join(out, "episodes.jsonl")) as f:
                lines = [json.loads(line) for line in f]
            self.assertEqual([e["trajectory_hash"] for e in lines],
                             [e["trajectory_hash"] for e in mine["episode_results"]])
            with open(os.path.join(out, "scenario.yaml")) as f:
                self.assertIn("kind: python", f.read())
            with self.assertRaisesRegex(quadplan.InputError, "quadplan"):
                quadplan.run(path, episodes=3, planner=PythonPlannerTest.Hover(), out=out)
            again = quadplan.run(path, episodes=3, planner=PythonPlannerTest.Hover(), out=out,
                                 force=True)
            self.assertEqual(again["success_fraction"], mine["success_fraction"])
        self.assertIsNone(quadplan.run(path, episodes=1)["out"])

    def test_the_python_greedy_example_flies_what_the_process_greedy_flies(self):
        spec = importlib.util.spec_from_file_location(
            "python_greedy", os.path.join(support.SOURCE, "examples", "python_greedy.py"))
        example = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(example)
        path = support.scenario("moving.yaml")
        mine = quadplan.run(path, episodes=4, planner=example.Greedy(brake=1.2), obs_type="state")
        process = json.dumps({"kind": "process", "params": {"brake": 1.2}, "command": [
            sys.executable, os.path.join(support.SOURCE, "examples", "process_greedy.py")]})
        theirs = quadplan.run(path, episodes=4, overrides={"planner": process})
        self.assertEqual([e["trajectory_hash"] for e in mine["episode_results"]],
                         [e["trajectory_hash"] for e in theirs["episode_results"]])
        self.assertGreater(mine["mean_path_length_m"], 1.0)

    def test_bench_adds_the_object_as_a_row_and_writes_the_clis_folder_when_asked(self):
        path = support.data("tiny-bench.yaml")
        result = quadplan.bench(path, episodes=2, planner=PythonPlannerTest.Hover())
        self.assertIsNone(result["out"])
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "bench")
            written = quadplan.bench(path, episodes=2, planner=PythonPlannerTest.Hover(), out=out)
            self.assertEqual(written["out"], out)
            with open(os.path.join(out, "bench.json")) as f:
                self.assertEqual(json.load(f)["planners"], written["planners"])
            with open(os.path.join(out, "PythonPlannerTest.Hover", "summary.json")) as f:
                self.assertEqual(json.load(f)["planner_config"],
                                 {"label": "PythonPlannerTest.Hover", "kind": "python",
                                  "class": "PythonPlannerTest.Hover"})
            for label in ("hover", "greedy", "uniform2", "PythonPlannerTest.Hover"):
                self.assertTrue(os.path.isdir(os.path.join(out, label, "trajectories")), label)
            self.assertTrue(os.path.isfile(os.path.join(out, "table.md")))
            with self.assertRaisesRegex(quadplan.InputError, "quadplan"):
                quadplan.bench(path, episodes=2, out=out)
            quadplan.bench(path, episodes=2, out=out, force=True)
        rows = {p["label"]: p for p in result["planners"]}
        self.assertEqual(rows["PythonPlannerTest.Hover"]["kind"], "python")
        self.assertEqual(rows["PythonPlannerTest.Hover"]["success_fraction"],
                         rows["hover"]["success_fraction"])
        self.assertEqual(rows["PythonPlannerTest.Hover"]["mean_steps"], rows["hover"]["mean_steps"])
        with self.assertRaisesRegex(quadplan.InputError, "runs on one thread"):
            quadplan.stress(path, label="hover", episodes=10, threads=2,
                            planner=PythonPlannerTest.Hover())

    def test_a_class_makes_an_object_per_thread_and_flies_what_one_object_flies(self):
        path = support.scenario("moving.yaml")
        made = []

        def make():
            made.append(PythonPlannerTest.Hover())
            return made[-1]

        threaded = quadplan.run(path, episodes=6, threads=2, planner=make)
        one = quadplan.run(path, episodes=6, planner=PythonPlannerTest.Hover())
        self.assertEqual([e["trajectory_hash"] for e in threaded["episode_results"]],
                         [e["trajectory_hash"] for e in one["episode_results"]])
        self.assertEqual(len(made), 2)
        self.assertEqual(sorted(s for m in made for s in m.seeds),
                         sorted(e["seed"] for e in one["episode_results"]))
        stressed = quadplan.stress(path, method="subset", episodes=120, keep=2, threads=2,
                                   planner=PythonPlannerTest.Hover)
        alone = quadplan.stress(path, method="subset", episodes=120, keep=2,
                                planner=PythonPlannerTest.Hover())
        self.assertEqual(stressed["failure_probability"], alone["failure_probability"])
        self.assertEqual(stressed["planner"]["class"], "PythonPlannerTest.Hover")


def load_example(name):
    spec = importlib.util.spec_from_file_location(
        name, os.path.join(support.SOURCE, "examples", name + ".py"))
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    return example


class ContinuousActionsTest(unittest.TestCase):
    """task.actions: continuous from Python: a Box action space in Env and VectorEnv, directions
    from planner objects in run and stress."""

    CONTINUOUS = {"task.actions": "continuous", "task.max_steps": 40}

    def test_env_takes_directions_and_an_axis_flies_its_discrete_action(self):
        path = support.scenario("moving.yaml")
        env = quadplan.Env(path, overrides=self.CONTINUOUS, obs_type="state")
        discrete = quadplan.Env(path, overrides={"task.max_steps": 40}, obs_type="state")
        self.assertEqual(env.action_space.shape, (3,))
        np.testing.assert_array_equal(env.action_space.low, [-1, -1, -1])
        np.testing.assert_array_equal(env.action_space.high, [1, 1, 1])
        env.reset(seed=5)
        discrete.reset(seed=5)
        for action, direction in ((1, [1, 0, 0]), (4, (0, -1, 0)), (0, np.zeros(3))):
            a, b = env.step(direction), discrete.step(action)
            np.testing.assert_array_equal(a[0], b[0])  # the same state, bit for bit
            self.assertEqual(a[1:4], b[1:4])
        with self.assertRaisesRegex(quadplan.InputError, "3 finite numbers"):
            env.step(1)
        with self.assertRaisesRegex(quadplan.InputError, "3 finite numbers"):
            env.step([np.nan, 0, 0])
        with self.assertRaisesRegex(TypeError, r"expected an integer in \[0, 7\)"):
            discrete.step([1, 0, 0])
        # A corner of the Box is shortened to length 1: it flies what the unit diagonal flies.
        corner, unit = quadplan.Env(path, overrides=self.CONTINUOUS, obs_type="state"), env
        corner.reset(seed=6)
        unit.reset(seed=6)
        np.testing.assert_array_equal(corner.step([1, 1, 1])[0],
                                      unit.step(np.ones(3) / np.sqrt(3))[0])
        with self.assertRaisesRegex(quadplan.InputError, "continuous"):
            quadplan.Planner({"kind": "greedy"}).decide(env)

    def test_vector_env_steps_each_env_as_a_lone_env(self):
        path = support.scenario("moving.yaml")
        vec = quadplan.VectorEnv(path, 2, overrides=self.CONTINUOUS, obs_type="state")
        self.assertEqual((vec.single_action_space.shape, vec.action_space.shape), ((3,), (2, 3)))
        lone = [quadplan.Env(path, overrides=self.CONTINUOUS, obs_type="state") for _ in range(2)]
        vec.reset(seed=10)
        for i, e in enumerate(lone):
            e.reset(seed=10 + i)
        rng = np.random.default_rng(1)
        for _ in range(5):
            actions = rng.uniform(-1, 1, (2, 3)).astype(np.float32)
            obs, rewards, *_ = vec.step(actions)
            for i, e in enumerate(lone):
                np.testing.assert_array_equal(obs[i], e.step(actions[i])[0])
        with self.assertRaisesRegex(quadplan.InputError, r"\(2, 3\)"):
            vec.step([0, 1])

    def test_a_python_direction_planner_flies_what_the_plugin_and_process_fly(self):
        path = support.scenario("moving.yaml")
        example = load_example("python_greedy")
        mine = quadplan.run(path, episodes=4, planner=example.GreedyDirection(brake=1.2),
                            obs_type="state", overrides=self.CONTINUOUS, trajectories=True)
        process = {"kind": "process", "params": {"brake": 1.2}, "command": [
            sys.executable, os.path.join(support.SOURCE, "examples", "process_greedy.py")]}
        theirs = quadplan.run(path, episodes=4,
                              overrides=dict(self.CONTINUOUS, planner=json.dumps(process)))
        self.assertEqual([e["trajectory_hash"] for e in mine["episode_results"]],
                         [e["trajectory_hash"] for e in theirs["episode_results"]])
        rows = mine["episode_results"][0]["trajectory"]
        columns = quadplan.TRAJECTORY_COLUMNS
        direction = rows[:-1, columns.index("ax"):columns.index("az") + 1]
        self.assertTrue((rows[:-1, columns.index("action")] == -1).all())
        self.assertTrue((np.linalg.norm(direction, axis=1) <= 1 + 1e-9).all())
        self.assertTrue((np.count_nonzero(direction, axis=1) > 1).any())  # off the axes
        stressed = quadplan.stress(path, method="subset", episodes=120, keep=1, obs_type="state",
                                   planner=example.GreedyDirection, overrides=self.CONTINUOUS)
        for failure in stressed["failures"]:
            self.assertTrue(failure["replays"])
            self.assertIsNone(failure["diverged_at_decision"])
            self.assertIn("actions: continuous", failure["scenario"])

    def test_bad_directions_and_discrete_planners_are_clear_errors(self):
        path = support.data("tiny.yaml")
        for bad in (1, [1, 0], "abc", [0, float("inf"), 0]):
            with self.subTest(action=bad):
                planner = type("P", (), {"decide": lambda self, obs: self.value, "value": bad})()
                with self.assertRaisesRegex(quadplan.InputError, "3 finite numbers"):
                    quadplan.run(path, episodes=1, planner=planner,
                                 overrides={"task.actions": "continuous"})
        with self.assertRaisesRegex(quadplan.InputError, "discrete actions only"):
            quadplan.run(path, episodes=1, overrides={"task.actions": "continuous"})


if __name__ == "__main__":
    unittest.main()
