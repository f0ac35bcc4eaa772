# The seed paper's Fig. 1: one fixed start, many goals, the same static spheres in every episode.
# Only placed spheres (count: 0), so every episode meets the same layout; each draws its own
# random goal. Draw all the paths in one still:
#   quadplan run scenarios/fan.yaml && quadplan render --from out/fan --overlay
name: fan
seed: 3
episodes: 12
world:
  bounds: {min: [-10, -10, 0], max: [10, 10, 10]}  # m
  obstacles:
    count: 0
    placed:
      - {center: [-6.5, -1.7, 2.4], radius: 0.8}
      - {center: [-1.7, 7, 7.3], radius: 0.6}
      - {center: [-4.4, 0.6, 3.5], radius: 1.1}
      - {center: [-6.5, -4.7, 8.2], radius: 0.7}
      - {center: [4.8, 4.7, 3], radius: 1.2}
      - {center: [2.1, 3.8, 7.6], radius: 0.8}
      - {center: [-6.4, 1.7, 6.1], radius: 1.2}
      - {center: [5.6, 0.7, 3.7], radius: 1.3}
      - {center: [-3.2, 5.2, 1.5], radius: 0.7}
      - {center: [2.1, -3.7, 5.3], radius: 0.6}
      - {center: [-2.5, 8.1, 2.8], radius: 0.9}
      - {center: [-6.2, -6.8, 3.2], radius: 1.2}
      - {center: [-0.7, -7.6, 6.5], radius: 0.7}
      - {center: [7.1, 3.7, 8], radius: 1.2}
      - {center: [7.5, -2.7, 1.5], radius: 0.9}
      - {center: [-5.6, 4.8, 3.9], radius: 0.6}
      - {center: [-6.6, 7.9, 4.4], radius: 0.8}
      - {center: [8.2, -6.2, 5.2], radius: 0.8}
      - {center: [-4.1, -4.3, 2.7], radius: 0.6}
      - {center: [6.1, -5.9, 1.7], radius: 0.8}
      - {center: [1, 7.7, 4.4], radius: 1.2}
      - {center: [6.6, -2.5, 6], radius: 1.2}
vehicle:
  start: [0, 0, 5]
  goal: random                # uniform in the bounds, clear of the spheres
  min_goal_distance: 7.0      # m
task:
  decision_rate: 5            # Hz
  max_steps: 150              # decisions (30 s)
  goal_tolerance: 0.5         # m
  safety_distance: 1.0        # m
planner: {kind: opd, budget: 7000, gamma: 0.9}
