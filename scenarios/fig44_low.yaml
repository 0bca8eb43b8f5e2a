# Thesis Fig. 4.4, low trust, as a mission (hri run). Same workspace as fig44.yaml: the robot
# starts in region 5 and must reach region 15; two obstacles leave a 0.3 m gap through
# region 10, which the grid over-approximates as an obstacle (and marks risky).
# Low trust: the operator does not take over; the robot plans the safe, long way round (Fig. 4.4a).
name: fig44_low
description: "Low trust: the operator does not take over; the robot plans the safe, long way round (Fig. 4.4a)."
seed: 0
workspace:
  cols: 5
  rows: 5
  cell_size: 1.0
  obstacles:
    - polygon: [[1.0, 1.1], [4.35, 1.1], [4.35, 1.9], [1.0, 1.9]]
    - polygon: [[4.65, 1.1], [5.0, 1.1], [5.0, 1.9], [4.65, 1.9]]
  regions:
    region5: [[4, 0]]
    region10: [[4, 1]]
    region15: [[4, 2]]
robots:
  - id: r1
    start: [4, 0]
    sensor_range: 2.0
    initial_trust: 0.3
goals: [region15]
operator:
  consent_threshold: 0.6
  clearance: 0.12          # metres at full performance: fits through the 0.3 m gap
  release_distance: 0.05
max_steps: 400
