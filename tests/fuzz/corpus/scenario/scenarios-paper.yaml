# The seed paper's setting: the quadrotor starts at the origin of a 20 m cube filled with 30 static
# spheres and flies to a random goal at least 8 m away, 100 times.
name: paper
seed: 1
episodes: 100
world:
  bounds: {min: [-10, -10, -10], max: [10, 10, 10]}  # m
  physics_rate: 100                                  # Hz
  map_resolution: 0.2                                # m
  obstacles:
    count: 30
    radius: [0.5, 1.2]        # m
    clearance: 2.0            # m kept free around start and goal
    motion: static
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
