"""Env.render(): the same pixels as `quadplan render`'s still of the same episode."""

import os
import unittest

import numpy as np

import quadplan
import support


class RenderTest(unittest.TestCase):
    def test_matches_quadplan_render_still(self):
        path, episode = support.data("tiny.yaml"), 1
        out = os.path.join(support.scratch(), "render")
        greedy = {"planner": {"kind": "greedy"}}  # tiny.yaml's own planner only hovers
        # Env.render() draws no labels.
        support.quadplan("render", path, "--episode", str(episode), "--quiet", "--out", out,
                         "--set", "planner={kind: greedy}", "--label", "none")
        still = support.read_png(os.path.join(out, f"episode-{episode}.png"))

        env = quadplan.Env(path, overrides=greedy, render_mode="rgb_array")
        planner = quadplan.Planner.of_scenario(path, overrides=greedy)
        seed = quadplan.run(path, overrides=greedy)["episode_results"][episode]["seed"]
        env.reset(seed=seed)
        first = env.render()
        while True:
            _, _, terminated, truncated, _ = env.step(planner.decide(env))
            if terminated or truncated:
                break
        image = env.render()
        self.assertEqual((image.shape, image.dtype), ((480, 640, 3), np.uint8))
        self.assertGreater(len(np.unique(image.reshape(-1, 3), axis=0)), 10)  # not blank
        self.assertFalse(np.array_equal(first, image))  # the path grew
        np.testing.assert_array_equal(image, still)

    def test_render_size(self):
        env = quadplan.Env(support.data("tiny.yaml"), render_mode="rgb_array",
                           render_size=(64, 48))
        env.reset(seed=1)
        self.assertEqual(env.render().shape, (48, 64, 3))
        for size in ((8, 48), (64, 5000)):
            env = quadplan.Env(support.data("tiny.yaml"), render_mode="rgb_array", render_size=size)
            env.reset(seed=1)
            with self.assertRaisesRegex(quadplan.InputError, r"render_size: .* \[16, 4096\]"):
                env.render()


if __name__ == "__main__":
    unittest.main()
