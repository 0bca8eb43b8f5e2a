# A wrong decomposition of thesis Fig. 4.3: the goal in region 8 is assigned to no robot.
# `hri verify` fails the coverage obligation and the composition obligation (the robots'
# guarantees no longer imply the team specification; the counterexample never visits
# region 8).
name: fig43_dropped_goal
description: Fig. 4.3 with region 8 assigned to no robot (decomposition drops a goal).
workspace:
  cols: 3
  rows: 3
  obstacles:
    - [1, 1]
  regions:
    region1: [[0, 2]]
    region2: [[1, 2]]
    region3: [[2, 2]]
    region4: [[0, 1]]
    region5: [[1, 1]]
    region6: [[2, 1]]
    region7: [[0, 0]]
    region8: [[1, 0]]
    region9: [[2, 0]]
robots:
  - id: r1
    start: [1, 2]
  - id: r2
    start: [2, 1]
goals: [region4, region8]
assignment:
  r1: [region4]
  r2: []
