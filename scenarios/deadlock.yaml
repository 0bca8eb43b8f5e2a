# A deadlock only the supervisor can solve (thesis sections 4.3.1 and 4.5): a one-cell-wide
# corridor with a single side pocket at [3, 0]. Head-on in the corridor, the lower-priority
# robot cannot replan around the other; after the protocol's bounds the human supervisor
# plans for both robots at once (one steps into the pocket and lets the other pass).
name: deadlock
description: Head-on in a corridor with one side pocket; the supervisor plans for both robots.
obstacles_known: true
workspace:
  cols: 7
  rows: 3
  obstacles: [[0, 0], [1, 0], [2, 0], [4, 0], [5, 0], [6, 0],
              [0, 2], [1, 2], [2, 2], [3, 2], [4, 2], [5, 2], [6, 2]]
robots:
  - id: r1
    start: [0, 1]
    final_goals: [[6, 1]]
    priority: 2
  - id: r2
    start: [6, 1]
    final_goals: [[0, 1]]
    priority: 1
protocol:
  wait_bound: 3
  replan_bound: 2
max_steps: 600
