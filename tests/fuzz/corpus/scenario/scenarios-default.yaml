# The demo: five episodes from one corner of the box to the other, through about fifteen random
# spheres that drift in straight lines (bouncing off the walls) at up to 0.5 m/s.
# Every field is described in scenarios/README.md; anything left out takes its default.
name: default
seed: 1
episodes: 5
world:
  bounds: {min: [-10, -10, 0], max: [10, 10, 10]}   # m
  physics_rate: 100                                 # Hz
  map_resolution: 0.2                               # m
  obstacles:
    count: 15
    radius: [0.5, 1.2]        # m
    clearance: 2.0            # m kept free around start and goal
    motion: linear            # each sphere gets its own speed from the range: some barely move
    speed: [0.0, 0.5]         # m/s
vehicle:
  start: [-7, -7, 2]
  goal: [7, 7, 6]
  radius: 0.3                 # m
  mass: 1.0                   # kg
  friction: [0.3, 0.3, 0.3]   # 1/s per axis
  beta: 1.0                   # m/s^2 per unit action
task:
  decision_rate: 5            # Hz
  max_steps: 150              # decisions (30 s)
  goal_tolerance: 0.5         # m
  safety_distance: 1.0        # m
sensor: {rays: 26, range: 10.0}
planner: {kind: uniform, depth: 3, gamma: 0.9}
