# Obstacle avoidance with operator path planning (thesis chapter 3, Fig. 3.2).
# 4 waypoints 150 m apart along x on a semicircle of radius 300 m; three box obstacles:
# on the first leg, after waypoint 2, and close to the last waypoint.
kind: obstacles
name: obstacle avoidance, chapter 3
waypoints:
  - [-150.0, 259.81, 5.0]
  - [0.0, 300.0, 5.0]
  - [150.0, 259.81, 5.0]
  - [300.0, 0.0, 5.0]
start: {x: -300.0, y: 0.0, z: 5.0, psi_deg: 90.0, u: 0.0}
radius_m: 5.0
max_time_s: 1000.0
obstacles:
  - {center: [-190.0, 190.0], size: [20.0, 20.0]}
  - {center: [75.0, 285.0], size: [20.0, 20.0]}
  - {center: [285.0, 40.0], size: [16.0, 16.0]}
control:
  u0: 2.0
  dt: 0.01
  q_x: [10, 0, 10, 1, 1, 1, 1, 1]
  q_r_auto: 10.0          # eq. 3.7
  q_r_manual: 0.0
  r_auto: [50, 50, 1]     # R2
  manual_factor: 10.0     # R1 = 10 R2
  engagement_weight: 200.0  # per-sample cost of calling the operator (not in the thesis)
  sensor_range_m: 25.0
  clearance_m: 10.0       # distance the operator keeps from obstacles
  planning_time_s: 5.0    # time the operator needs to send a new path (the vehicle coasts meanwhile)
  epsilon: 0.1
  hold_steps: 100
  max_riccati_steps: 300
