# Thesis section 4.5: the ISR mission. Three robots, six goals, sixteen obstacles on a
# 12 x 12 grid of 1 m cells (our own placement matching the description: obstacles spread
# over the workspace, two pairs of obstacles with gaps a human could route through, one of
# them around cells (3, 10) and (4, 10) as in Fig. 4.6). Here all obstacles are known and
# each robot plans alone; the mission with unknown obstacles and trust comes with `hri run`.
name: isr
description: Three robots, six goals, sixteen obstacles (thesis section 4.5).
seed: 7
workspace:
  cols: 12
  rows: 12
  cell_size: 1.0
  obstacles:
    - [2, 2]
    - [6, 1]
    - [9, 3]
    - [1, 5]
    - [5, 4]
    - [7, 6]
    - [10, 6]
    - [2, 8]
    - [6, 8]
    - [9, 9]
    - [0, 10]
    - [7, 10]
    - polygon: [[3.0, 10.05], [3.6, 10.05], [3.6, 10.95], [3.0, 10.95]]
    - polygon: [[4.4, 10.05], [5.0, 10.05], [5.0, 10.95], [4.4, 10.95]]
    - polygon: [[4.0, 7.0], [4.9, 7.0], [4.9, 7.35], [4.0, 7.35]]
    - polygon: [[4.0, 7.65], [4.9, 7.65], [4.9, 8.0], [4.0, 8.0]]
robots:
  - id: r1
    start: [1, 0]
  - id: r2
    start: [5, 0]
  - id: r3
    start: [10, 0]
goals: [[3, 11], [6, 9], [10, 11], [2, 6], [8, 4], [11, 8]]
