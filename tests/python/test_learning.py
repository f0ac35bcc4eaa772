"""End to end: a plain-numpy policy-gradient loop (REINFORCE, linear softmax policy) learns
tests/data/straight.yaml (goal 4 m ahead, no obstacles) through quadplan.VectorEnv."""

import time
import unittest

import numpy as np

import quadplan
import support

GAMMA = 0.95        # discount of the return, and the env's: reaching earns the goal's value
LEARNING_RATE = 5.0


def inputs(obs):
    """Velocity and goal offset features, plus a constant: (N, 7)."""
    return np.hstack([obs[:, :6], np.ones((len(obs), 1), np.float32)])


def probabilities(weights, x):
    logits = x @ weights
    logits -= logits.max(axis=1, keepdims=True)
    p = np.exp(logits)
    return p / p.sum(axis=1, keepdims=True)


def success_rate(venv, weights, rng, episodes):
    """Fraction of `episodes` finished episodes that reached the goal, sampling the policy."""
    obs, _ = venv.reset(seed=1000)
    reached = ended = 0
    while ended < episodes:
        p = probabilities(weights, inputs(obs))
        actions = (p.cumsum(axis=1) > rng.random((len(p), 1))).argmax(axis=1)
        obs, _, terminated, truncated, info = venv.step(actions)
        done = terminated | truncated
        if done.any():
            reached += int(np.sum(info["final_info"]["outcome"][done] == "reached"))
        ended += int(done.sum())
    return reached / ended


def train(venv, weights, rng, iterations, steps):
    """REINFORCE on batches of `steps` vector steps; episodes cut by a batch's end are bootstrapped
    with nothing (a slight bias, fine here)."""
    n = venv.num_envs
    obs, _ = venv.reset(seed=0)
    for _ in range(iterations):
        xs, acts, rewards, dones = [], [], [], []
        for _ in range(steps):
            x = inputs(obs)
            p = probabilities(weights, x)
            a = (p.cumsum(axis=1) > rng.random((n, 1))).argmax(axis=1)
            obs, r, terminated, truncated, info = venv.step(a)
            xs.append(x)
            acts.append(a)
            rewards.append(r)
            dones.append(terminated | truncated)
        returns = np.zeros((steps, n))
        g = np.zeros(n)
        for t in reversed(range(steps)):
            g = rewards[t] + GAMMA * g * (~dones[t])
            returns[t] = g
        advantage = (returns - returns.mean()) / (returns.std() + 1e-8)
        x = np.concatenate(xs)
        a = np.concatenate(acts)
        p = probabilities(weights, x)
        grad_logits = -p
        grad_logits[np.arange(len(a)), a] += 1.0
        weights += LEARNING_RATE * x.T @ (grad_logits * advantage.reshape(-1, 1)) / len(a)
    return weights


class LearningLoopTest(unittest.TestCase):
    def test_policy_gradient_learns_straight(self):
        # Same-step autoreset: every step of the batch is a step of some episode.
        venv = quadplan.VectorEnv(support.data("straight.yaml"), num_envs=8, threads=2,
                                  gamma=GAMMA, autoreset_mode="same_step")
        rng = np.random.default_rng(0)
        weights = np.zeros((7, quadplan.ACTION_COUNT))  # the uniform random policy
        before = success_rate(venv, weights, rng, 40)
        begin = time.time()
        weights = train(venv, weights, rng, iterations=80, steps=64)
        after = success_rate(venv, weights, rng, 100)
        print(f"\nsuccess {before:.2f} -> {after:.2f} after 80 x 64 x 8 steps "
              f"({time.time() - begin:.1f} s)")
        self.assertLess(before, 0.2)
        self.assertGreaterEqual(after, 0.9)


if __name__ == "__main__":
    unittest.main()
