# The paper's setting with moving obstacles: 25 random spheres in straight-line motion plus one
# orbiting and one random-walking sphere placed by hand, 20 episodes.
name: moving
seed: 1
episodes: 20
world:
  bounds: {min: [-10, -10, -10], max: [10, 10, 10]}  # m
  physics_rate: 100                                  # Hz
  map_resolution: 0.2                                # m
  obstacles:
    count: 25
    radius: [0.5, 1.2]        # m
    clearance: 2.0            # m kept free around start and goal
    motion: linear            # of the random spheres
    speed: [0.2, 1.0]         # m/s
    orbit_radius: 2.0         # m, for the orbiting sphere below
    walk_time_constant: 1.0   # s, for the random-walking sphere below
    placed:
      - {center: [4, 0, 0], radius: 1.0, motion: orbit, speed: 0.6}
      - {center: [-4, 3, 2], radius: 0.8, motion: random_walk, speed: 0.8}
vehicle:
  start: [0, 0, 0]
  goal: random                # uniform in the bounds, at least min_goal_distance from the start
  min_goal_distance: 8.0      # m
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
