# A wrong decomposition of thesis Fig. 4.3: regions 1 and 3 are obstacles too, so robot 1's
# only way from region 2 to region 4 crosses the obstacle in region 5. `hri verify` fails
# r1's implementation obligation; the counterexample is r1's shortest path to region 4
# ignoring the obstacles (through region 5).
name: fig43_blocked
description: Fig. 4.3 where robot 1's only path to region 4 crosses region 5.
workspace:
  cols: 3
  rows: 3
  obstacles:
    - [1, 1]
    - [0, 2]
    - [2, 2]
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
  r2: [region8]
