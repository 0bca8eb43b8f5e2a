# Ordered visits across a gap (issue 13). The robot's own task is a sequence: the pickup,
# then the dropoff, then home. A wall it does not know yet separates the pickup from the
# dropoff; its one short way through is a 0.3 m gap (the grid marks the cell risky, an
# obstacle the robot cannot plan through), the long way goes round the wall's west end.
# Trusted, the robot asks the operator, who draws a path through the gap. The sequence
# keeps its place when the robot replans (the wall found half way, the end of the human
# path): the pickup is not visited again.
name: sequence
description: ordered visits pickup, dropoff, home, across a gap where the operator helps
seed: 0
workspace:
  cols: 8
  rows: 6
  obstacles:
    - polygon: [[1.0, 3.1], [7.35, 3.1], [7.35, 3.9], [1.0, 3.9]]
    - polygon: [[7.65, 3.1], [8.0, 3.1], [8.0, 3.9], [7.65, 3.9]]
  regions:
    pickup: [[7, 0]]
    dropoff: [[7, 5]]
    home: [[3, 0]]
robots:
  - id: r1
    start: [3, 1]
    sensor_range: 1.2
    comm_range: 3.0
    initial_trust: 0.9
    spec: "F (pickup & F (dropoff & F home))"
operator:
  consent_threshold: 0.6
  clearance: 0.12          # metres at full performance: fits through the 0.3 m gap
  release_distance: 0.05
max_steps: 1500
