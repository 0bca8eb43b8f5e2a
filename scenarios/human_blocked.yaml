# A robot on a human path meets a robot with work left head-on in a one-cell corridor
# (issue 10, liveness). r1 is trusted: the operator plans it straight up through the 0.3 m
# gap in [4, 1] and the corridor x = 4 (cells [2..3, 2..4] are blocked) to [4, 5]. r2 ranks
# higher and comes down the corridor to its goal [4, 2]: r1 loses the head-on but cannot
# replan on a human path, and r2 has no way round r1. After protocol.wait_bound waits r2
# moves aside off the operator's path (give_way, reason wait_bound) and plans on.
name: human_blocked
description: A robot on a human path is blocked head-on by a robot with work left; after the wait bound it gives way.
seed: 0
workspace:
  cols: 5
  rows: 7
  cell_size: 1.0
  obstacles:
    - polygon: [[1.0, 1.1], [4.35, 1.1], [4.35, 1.9], [1.0, 1.9]]
    - polygon: [[4.65, 1.1], [5.0, 1.1], [5.0, 1.9], [4.65, 1.9]]
    - [3, 2]
    - [2, 2]
    - [2, 3]
    - [2, 4]
    - [3, 4]
    - [3, 3]
robots:
  - id: r1
    start: [4, 0]
    sensor_range: 2.0
    initial_trust: 0.9
    goals: [[4, 5]]
  - id: r2
    start: [4, 5]
    priority: 5
    initial_trust: 0.3
    goals: [[4, 2]]
operator:
  model: ideal
  consent_threshold: 0.6
  clearance: 0.12
  release_distance: 0.05
max_steps: 600
