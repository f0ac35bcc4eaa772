#!/usr/bin/env python3
"""A planner of your own as a Python object: steers toward the goal, braking as it nears it
(examples/plugin_greedy.c's arithmetic, so the two fly the same trajectories bit for bit).
GreedyDirection is the same for a scenario with task.actions: continuous: it flies the braked
offset to the goal itself, shortened to length 1.

    PYTHONPATH=build/python build/venv/bin/python examples/python_greedy.py scenarios/moving.yaml

runs it on the scenario's episodes, then searches for where it fails (subset simulation, two
threads: the class makes one object per worker) and prints the failures it hands back.
"""
import math
import sys

import quadplan


class Greedy:
    def __init__(self, brake=1.5):
        self.brake = brake  # s: how far ahead the velocity is taken into account

    def reset(self, seed):
        pass  # a deterministic planner has nothing to reseed; a random one seeds here

    def decide(self, observation):
        """obs_type="state": position (0:3), velocity (3:6), goal (6:9), then the spheres."""
        best, best_value = 0, 0.0  # hover unless some component asks for more
        for axis in range(3):
            want = (observation[6 + axis] - observation[axis]
                    - self.brake * observation[3 + axis])
            if abs(want) > best_value:
                best_value = abs(want)
                best = 1 + 2 * axis + (1 if want < 0 else 0)  # +x, -x, +y, -y, +z, -z
        return best


class GreedyDirection(Greedy):
    def decide(self, observation):
        """An acceleration direction (3 numbers, length <= 1) for task.actions: continuous."""
        want = [observation[6 + a] - observation[a] - self.brake * observation[3 + a]
                for a in range(3)]
        scale = max(1.0, math.sqrt(want[0] * want[0] + want[1] * want[1] + want[2] * want[2]))
        return [w / scale for w in want]


def main(scenario):
    summary = quadplan.run(scenario, planner=Greedy(), obs_type="state")
    print(f"{summary['episodes']} episodes: success {summary['success_fraction']:.2f}, "
          f"{summary['collisions']} collisions")
    stress = quadplan.stress(scenario, planner=Greedy, obs_type="state", method="subset",
                             episodes=500, threads=2, keep=3)
    p = stress["failure_probability"]
    print(f"P(failure) = {p['estimate']:.3g} (95% CI {p['ci95'][0]:.3g}-{p['ci95'][1]:.3g})")
    for failure in stress["failures"]:  # each a scenario that fails again under quadplan.run
        header = failure["scenario"].splitlines()[0]
        print(f"{header}, robustness {failure['robustness']:.3f} m")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenarios/moving.yaml")
