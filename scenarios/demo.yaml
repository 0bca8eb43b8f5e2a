# The example scenario of the project's documentation: one robot, a 10 x 10 grid.
name: demo
description: One robot visits two team goals and its own goal, ends in its final goal.
workspace:
  cols: 10
  rows: 10
  cell_size: 1.0
  obstacles:
    - [3, 4]
    - [4, 4]
    - [5, 4]
    - [6, 6]
    - polygon: [[2.2, 5.1], [2.8, 5.1], [2.8, 5.9]]
robots:
  - id: r1
    start: [0, 0]
    goals: [[9, 9]]
    final_goals: [[9, 0]]
goals: [[3, 7], [6, 2]]
final_goals: []
spec: "G !(x5y5)"
