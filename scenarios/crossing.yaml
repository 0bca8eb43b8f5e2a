# Crossing paths (thesis section 4.3.1): r1 goes east along row 3, r2 north along column 3;
# both would enter cell [3, 3] at the same step. r2 has the lower priority and waits.
name: crossing
description: Two robots whose paths cross at the same time; the lower-priority one waits.
obstacles_known: true
workspace:
  cols: 7
  rows: 7
robots:
  - id: r1
    start: [0, 3]
    final_goals: [[6, 3]]
    priority: 2
  - id: r2
    start: [3, 0]
    final_goals: [[3, 6]]
    priority: 1
max_steps: 400
