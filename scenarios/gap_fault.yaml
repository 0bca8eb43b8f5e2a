# A human plan that goes wrong (thesis section 4.4, the fault of Fig. 4.8). The operator
# plans straight up through a gap between two obstacles the robot has sensed; beyond the
# gap an obstacle the robot has not sensed yet (its sensor reaches 1.2 m) lies 0.1 m from
# the path. When the robot comes within the release distance (0.15 m) it stops, goes back
# to its previous cell and returns to robot planning: a fault, and trust drops.
name: gap_fault
description: A human plan through a gap is released near an unsensed obstacle; a fault lowers trust.
seed: 0
workspace:
  cols: 5
  rows: 6
  cell_size: 1.0
  obstacles:
    - polygon: [[1.0, 1.1], [4.3, 1.1], [4.3, 1.9], [1.0, 1.9]]
    - polygon: [[4.7, 1.1], [5.0, 1.1], [5.0, 1.9], [4.7, 1.9]]
    - polygon: [[4.0, 2.4], [4.4, 2.4], [4.4, 2.8], [4.0, 2.8]]
robots:
  - id: r1
    start: [4, 0]
    sensor_range: 1.2
    comm_range: 3.0
    initial_trust: 0.9
goals: [[4, 4]]
operator:
  consent_threshold: 0.8    # after one fault the operator no longer takes over
  clearance: 0.15
  release_distance: 0.15
max_steps: 600
