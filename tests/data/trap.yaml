# straight.yaml's task (start at the origin, the goal 4 m along +x, the same box) with a sphere
# just behind the goal and a safety distance so wide that the whole way lies inside it: every
# reward the planning model predicts on the way is 0, so a look-ahead search alone (greedy,
# uniform) hovers until the time limit, while a network trained on straight.yaml knows the goal
# is worth flying to. The friction is drawn per episode, so no two episodes fly the same path.
# The sensor's short range keeps the range readings at their maximum, as in straight.yaml.
name: trap
seed: 3
episodes: 10
world:
  bounds: {min: [-10, -10, -10], max: [10, 10, 10]}  # m
  map_max_distance: 5.0                               # m: at least safety distance + radius
  obstacles:
    count: 0
    placed:
      - {center: [4.9, 0, 0], radius: 0.5}  # m
vehicle:
  start: [0, 0, 0]
  goal: [4, 0, 0]
  friction: {min: 0.2, max: 0.5}  # 1/s, drawn per episode and axis
task:
  decision_rate: 5       # Hz
  max_steps: 40          # decisions (8 s)
  safety_distance: 4.5   # m: the start is already within it
sensor: {rays: 26, range: 0.3}
planner: {kind: hover}
