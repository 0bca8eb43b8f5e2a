# Two robots patrol two regions each (issue 13): r1 the west dock and the east tower, r2
# the east dock and the west tower, so their rounds cross in the middle of the map, where
# obstacles they do not know yet stand. Each robot's task is its own LTL formula; it
# follows its plan's loop round and round, replans around what it senses without losing
# its place in the round, and is done after `horizon` rounds.
name: patrol
description: two robots patrolling two regions each, with unknown obstacles
workspace:
  cols: 10
  rows: 8
  obstacles:
    - [4, 2]
    - [4, 3]
    - [4, 4]
    - [5, 5]
    - [6, 5]
    - polygon: [[2.1, 5.1], [2.9, 5.1], [2.9, 5.9], [2.1, 5.9]]
  regions:
    west_dock: [[0, 0], [1, 0]]
    west_tower: [[0, 7], [1, 7]]
    east_dock: [[8, 0], [9, 0]]
    east_tower: [[8, 7], [9, 7]]
robots:
  - id: r1
    start: [2, 3]
    spec: "G F west_dock & G F east_tower"
  - id: r2
    start: [7, 3]
    spec: "G F east_dock & G F west_tower"
horizon: 2
max_steps: 4000
