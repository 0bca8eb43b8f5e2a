# Thesis Fig. 4.4: the gap example. 25 regions on a 5 x 5 grid numbered row by row from
# the bottom left (region1 = [0, 0], region5 = [4, 0], region10 = [4, 1], region15 = [4, 2]).
# The robot starts in region 5 and must reach region 15. Two obstacles leave a 0.3 m gap
# through region 10: over-approximated, region 10 is an obstacle (and risky), so robot
# planning goes round the long way; a human may route through the gap.
name: fig44
description: Robot in region 5, goal in region 15, a gap between two obstacles through region 10.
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
goals: [region15]
