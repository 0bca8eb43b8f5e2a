# Head-on on the same cells (thesis section 4.3.1): r1 and r2 swap ends of row 1 of an open
# 7 x 3 grid. Their plans run opposite along the same cells; r2 (lower priority) replans
# around r1 through row 0 or 2.
name: head_on
description: Two robots head-on on the same cells; the lower-priority one replans.
obstacles_known: true
workspace:
  cols: 7
  rows: 3
robots:
  - id: r1
    start: [0, 1]
    final_goals: [[6, 1]]
    priority: 2
  - id: r2
    start: [6, 1]
    final_goals: [[0, 1]]
    priority: 1
max_steps: 400
