# Every motion at once, for the extract round trip: random spheres (their motion set per test),
# placed spheres of each motion, a friction range and a random goal, flown by MCTS (which draws
# from the episode's planner seed).
name: motions
seed: 11
episodes: 3
world:
  bounds: {min: [-6, -6, 0], max: [6, 6, 8]}
  obstacles:
    count: 8
    radius: [0.4, 0.8]
    clearance: 1.0
    motion: linear
    speed: [0.3, 1.0]
    orbit_radius: 1.5
    placed:
      - {center: [2, -2, 4], radius: 0.6, motion: orbit, speed: 0.8}
      - {center: [-2, 2, 3], radius: 0.5, motion: random_walk, speed: 0.9}
      - {center: [0, 3, 5], radius: 0.5, motion: linear, speed: 0.7}
      - {center: [3, 3, 2], radius: 0.7}
vehicle:
  start: [-4, -4, 2]
  goal: random
  min_goal_distance: 5
  friction: {min: 0.2, max: 0.5}
task:
  max_steps: 40
planner: {kind: mcts, budget: 150}
