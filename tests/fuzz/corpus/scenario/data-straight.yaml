# The trivial learning task: no obstacles, the goal 4 m straight ahead along +x.
name: straight
seed: 3
episodes: 10
world:
  bounds: {min: [-10, -10, -10], max: [10, 10, 10]}  # m
  obstacles: {count: 0}
vehicle:
  start: [0, 0, 0]
  goal: [4, 0, 0]
task:
  decision_rate: 5   # Hz
  max_steps: 40      # decisions (8 s)
sensor: {rays: 26, range: 10.0}
planner: {kind: hover}
