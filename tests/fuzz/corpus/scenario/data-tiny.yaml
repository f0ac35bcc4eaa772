# A scenario small enough for end-to-end tests: two short episodes, three static spheres, and a
# planner that only hovers.
name: tiny
seed: 7
episodes: 2
world:
  obstacles:
    count: 3
    radius: [0.5, 1.0]
vehicle:
  start: [-5, -5, 2]
  goal: [5, 5, 5]
task:
  max_steps: 20
planner: {kind: hover}
