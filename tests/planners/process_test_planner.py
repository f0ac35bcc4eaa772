#!/usr/bin/env python3
"""A process planner for the tests: hovers, and fails on purpose as its params say.

params: random (true: a random action each decision, not drawn from the seed: a planner that
is not deterministic), cycle (true: action step % 7), direction (a list answered as it is, for
task.actions: continuous), fail (exit, kill, hang, garbage, error, long_line, stderr_flood; none),
at_step (the decision it fails at, 3), every (fail only in episodes whose seed is a multiple
of it, 1), hello (ready, refuse, garbage, silent: how it answers hello).
"""
import json
import os
import random
import signal
import sys
import time

DIRECTIONS = [[0, 0, 0], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]

def answer(message):
    sys.stdout.write(json.dumps(message) + "\n")
    sys.stdout.flush()


def main():
    params, seed, continuous = {}, 0, False
    for line in sys.stdin:
        message = json.loads(line)
        if "hello" in message:
            params = message["hello"]["params"]
            continuous = message["hello"]["actions"] == "continuous"
            hello = params.get("hello", "ready")
            if hello == "refuse":
                answer({"error": "no such mode"})
                return
            if hello == "garbage":
                print("Welcome to my planner!", flush=True)
            elif hello == "silent":
                time.sleep(60)
            else:
                answer({"ready": True})
        elif "reset" in message:
            seed = message["reset"]["seed"]
        elif "observation" in message:
            step = message["observation"]["step"]
            fail = params.get("fail")
            if fail and step == params.get("at_step", 3) and seed % params.get("every", 1) == 0:
                print(f"failing on purpose: {fail} at step {step}", file=sys.stderr, flush=True)
                if fail == "exit":
                    sys.exit(3)
                if fail == "kill":
                    os.kill(os.getpid(), signal.SIGKILL)
                if fail == "hang":
                    time.sleep(60)
                if fail == "garbage":
                    print("{\"action\": \"up\"}", flush=True)
                    continue
                if fail == "error":
                    answer({"error": "lost my map"})
                    continue
                if fail == "long_line":
                    sys.stdout.write("x" * 200000)
                    sys.stdout.flush()
                    time.sleep(60)
                if fail == "stderr_flood":
                    for i in range(20000):
                        print(f"noise line {i}", file=sys.stderr)
            if "direction" in params:
                answer({"action": params["direction"]})
                continue
            action = 0
            if params.get("random"):
                action = random.SystemRandom().randrange(7)
            elif params.get("cycle"):
                action = step % 7
            answer({"action": DIRECTIONS[action] if continuous else action})


if __name__ == "__main__":
    main()
