# Thesis Fig. 4.3: specification decomposition for two robots with A-G contracts.
# Nine regions on a 3 x 3 grid, numbered like reading a page (region1 top left,
# region9 bottom right). Robot 1 starts in region 2 and must reach region 4; robot 2
# starts in region 6 and must reach region 8; the obstacle is region 5.
name: fig43
description: Two robots, goals in regions 4 and 8, obstacle in region 5 (thesis Fig. 4.3).
workspace:
  cols: 3
  rows: 3
  cell_size: 1.0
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
  r2: [region8]
