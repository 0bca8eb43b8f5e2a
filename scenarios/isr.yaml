# Thesis section 4.5: the ISR mission. Three robots, six goals and sixteen obstacles on a
# 12 x 12 grid of 1 m cells, the obstacles unknown until sensed (sensor range 3 m,
# communication range = sensor range, as in the thesis), equal initial trust.
# Our own placement matching the description: a wall across row 6 with a 0.8 m gap
# between two obstacles in cell [4, 6] (over-approximated: the cell is an obstacle, and
# risky), and a small obstacle beyond the gap, too far to be sensed when the operator
# plans a path through it. `hri plan` plans with every obstacle known; `hri run` runs the
# mission (robots sense, share maps, replan, ask the operator, fault, are re-assigned).
# After r2's fault the goals left are re-assigned by the documented rule (shares by trust,
# goals to slots by least distance): r1 and r3 get one slot each, r2's goal goes to r1,
# the nearer, which then asks for and follows the operator's path through the gap.
name: isr
description: Three robots, six goals, sixteen unknown obstacles, equal initial trust (thesis section 4.5).
seed: 7
workspace:
  cols: 12
  rows: 12
  cell_size: 1.0
  obstacles:
    # the wall across row 6 and its gap at x 4.1 .. 4.9
    - [0, 6]
    - [1, 6]
    - [2, 6]
    - polygon: [[3.0, 6.1], [4.1, 6.1], [4.1, 6.9], [3.0, 6.9]]
    - polygon: [[4.9, 6.1], [6.0, 6.1], [6.0, 6.9], [4.9, 6.9]]
    - [6, 6]
    - [7, 6]
    # beyond the gap, in cell [4, 8]
    - polygon: [[4.55, 8.3], [4.85, 8.3], [4.85, 8.6], [4.55, 8.6]]
    # near the starts
    - [3, 1]
    - [7, 1]
    - [6, 3]
    - [4, 3]
    - [5, 2]
    # north and east
    - [9, 9]
    - [10, 5]
    - [6, 9]
robots:
  - id: r1
    start: [1, 0]
  - id: r2
    start: [5, 0]
  - id: r3
    start: [10, 0]
goals: [[4, 9], [3, 11], [1, 4], [0, 3], [9, 2], [10, 8]]
max_steps: 3000
