# A bench whose episodes end every way: reached, collision, out of bounds and time limit (the
# results-database test checks each kind of row). Random goals in a small box, spheres moving
# across it, and a friction drawn per episode that is often far below the planners' nominal
# midpoint, so greedy look-ahead overshoots into the walls.
name: outcomes-bench
seed: 11
episodes: 8
world:
  bounds: {min: [-4, -4, -4], max: [4, 4, 4]}  # m
  obstacles:
    count: 3
    radius: [0.5, 1.0]   # m
    clearance: 0.5       # m
    motion: linear
    speed: [0.5, 1.5]    # m/s
vehicle:
  start: [0, 0, 0]
  goal: random
  min_goal_distance: 2.5                                # m
  friction: {min: [0.01, 0.01, 0.01], max: [0.6, 0.6, 0.6]}  # 1/s, drawn per episode
task:
  max_steps: 30         # decisions (6 s)
  goal_tolerance: 0.2   # m
compare:
  - {label: hover, kind: hover}
  - {label: greedy, kind: greedy}
  - {label: uniform2, kind: uniform, depth: 2}
