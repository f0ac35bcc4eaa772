#!/usr/bin/env python3
"""A planner of your own as another program: steers toward the goal, braking as it nears it.

quadplan runs it as `planner: {kind: process, command: [python3, process_greedy.py]}`, one
process per worker, and speaks protocol 1 with it in JSON lines (docs/your-planner.md):

  quadplan -> planner                                   planner -> quadplan
  {"hello": {"protocol": 1, "params": {...},            {"ready": true}  or  {"error": "why"}
             "actions": "discrete", ...}}
  {"reset": {"seed": 42}}                               (nothing)
  {"observation": {"step": 0, "position": [x, y, z],    {"action": 3}    (0 .. 6)
                   "velocity": [...], "goal": [...], ...}}

With the scenario's `task.actions: continuous`, hello says "actions": "continuous" and each
answer is an acceleration direction, {"action": [ax, ay, az]} with length <= 1: this planner
then flies the braked offset to the goal itself, shortened to length 1.

Anything it prints on stdout must be an answer; write logs to stderr (quadplan keeps the last
lines for the episode's record if the planner fails). The arithmetic is examples/plugin_greedy.c's,
so the two fly the same trajectories bit for bit.
"""
import json
import math
import sys


def decide(observation, brake):
    """The action whose acceleration points most along the braked offset to the goal."""
    goal, position, velocity = observation["goal"], observation["position"], observation["velocity"]
    best, best_value = 0, 0.0  # hover unless some component asks for more
    for axis in range(3):
        want = goal[axis] - position[axis] - brake * velocity[axis]
        if abs(want) > best_value:
            best_value = abs(want)
            best = 1 + 2 * axis + (1 if want < 0 else 0)  # +x, -x, +y, -y, +z, -z
    return best


def decide_direction(observation, brake):
    """The braked offset to the goal, shortened to length 1 (plugin_greedy.c's arithmetic)."""
    goal, position, velocity = observation["goal"], observation["position"], observation["velocity"]
    want = [goal[a] - position[a] - brake * velocity[a] for a in range(3)]
    scale = max(1.0, math.sqrt(want[0] * want[0] + want[1] * want[1] + want[2] * want[2]))
    return [w / scale for w in want]


def answer(message):
    sys.stdout.write(json.dumps(message) + "\n")
    sys.stdout.flush()  # a pipe is block-buffered: without this quadplan waits forever


def main():
    brake = 1.5  # s: how far ahead the velocity is taken into account
    choose = decide
    for line in sys.stdin:
        message = json.loads(line)
        if "observation" in message:
            answer({"action": choose(message["observation"], brake)})
        elif "reset" in message:
            pass  # a deterministic planner has nothing to reseed
        elif "hello" in message:
            brake = message["hello"]["params"].get("brake", brake)
            if message["hello"].get("actions") == "continuous":
                choose = decide_direction
            if isinstance(brake, bool) or not isinstance(brake, (int, float)) or not brake >= 0:
                answer({"error": "brake: must be a number >= 0 (s)"})
                return
            answer({"ready": True})


if __name__ == "__main__":
    main()
