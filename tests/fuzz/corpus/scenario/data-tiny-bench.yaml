# The smallest comparison for end-to-end tests of `quadplan bench`: three short episodes among
# three static spheres, flown by three cheap planners.
name: tiny-bench
seed: 7
episodes: 3
world:
  obstacles:
    count: 3
    radius: [0.5, 1.0]
vehicle:
  start: [-5, -5, 2]
  goal: [5, 5, 5]
task:
  max_steps: 20
compare:
  - {label: hover, kind: hover}
  - {label: greedy, kind: greedy}
  - {label: uniform2, kind: uniform, depth: 2}
