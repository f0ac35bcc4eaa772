# A rare failure for quadplan stress: the vehicle crosses the box from one face to the other
# (start and goal fixed) while 3 spheres cross its way in straight lines. opd-700 fails well
# under 1% of random episodes here; the failures are a sphere meeting the vehicle in mid-flight.
#   build/bin/quadplan stress scenarios/crossing.yaml --method cem --episodes 1000 --threads 2
name: crossing
seed: 11
episodes: 100
world:
  bounds: {min: [-10, -10, -10], max: [10, 10, 10]}  # m
  physics_rate: 100                                  # Hz
  obstacles:
    count: 3
    radius: [0.5, 1.0]  # m
    clearance: 2.0      # m kept free around start and goal
    motion: linear      # bouncing off the walls
    speed: [0.3, 1.0]   # m/s
vehicle:
  start: [-8, 0, 0]
  goal: [8, 0, 0]
  radius: 0.3         # m
  friction: [0.3, 0.3, 0.3]  # 1/s per axis
  beta: 1.0           # m/s^2 per unit action
task:
  decision_rate: 5    # Hz
  max_steps: 150      # decisions (30 s)
  goal_tolerance: 0.5 # m
sensor: {rays: 26, range: 10.0}
planner: {kind: opd, budget: 700, gamma: 0.9}
