# Cross-current study (thesis section 2.4, Table 2.1, Figs. 2.4-2.6).
# 8 waypoints on a semicircle of radius 300 m, 75 m apart along x; start at (-300, 0) at
# rest heading along +y (psi = 90 deg in NED); a 0.3 m/s current along +y over a band
# 200 m wide centred on x = 0. Copy this file and edit it; run with
#   hri auv crosscurrent my.yaml --mode all -o out/cc
kind: crosscurrent
name: cross current, section 2.4
mode: collaborative       # auto | manual | collaborative (--mode overrides)
waypoints:
  - [-225.0, 198.43, 5.0]
  - [-150.0, 259.81, 5.0]
  - [-75.0, 290.47, 5.0]
  - [0.0, 300.0, 5.0]
  - [75.0, 290.47, 5.0]
  - [150.0, 259.81, 5.0]
  - [225.0, 198.43, 5.0]
  - [300.0, 0.0, 5.0]
start: {x: -300.0, y: 0.0, z: 5.0, psi_deg: 90.0, u: 0.0}
radius_m: 5.0
max_time_s: 1000.0
current:
  center_x_m: 0.0
  width_m: 200.0
  velocity_mps: [0.0, 0.3, 0.0]
  edge_m: 0.0             # width of a smooth ramp at each edge (0: a sharp edge)
compensate_current: true  # the human model sees and compensates the drift
operator:                 # the human model's limits (0: an ideal operator)
  reaction_time_s: 0.5
  heading_noise_deg: 1.0
  cross_track_noise_m: 0.3
  noise_hold_s: 2.0
  seed: 1
control:
  u0: 2.0                 # cruise speed of the linearization, m/s (thesis: 2 m/s)
  dt: 0.01
  q_auto: [10, 0, 10, 1, 1, 1, 1, 1]
  r_auto: [1000, 500, 1]
  q_manual: [10, 0, 10, 1, 1, 1, 1, 1]
  r_manual: [1250, 100, 10]
  cross_track_weight: 0.1             # cost of e^2 per sample, both modes (not in the thesis)
  autopilot_cross_track_weight: 0.005 # what the still-water autopilot was designed with
  drift_persistence_s: 100.0          # T_d of the drift model
  observer_time_s: 5.0                # time constant of the drift observer
  tau_s: 500.0            # operator sensitivity tau_gamma
  gamma_weight: 100.0     # manual-mode cost q_gamma * gamma^2 per sample (not in the thesis)
  engagement_weight: 0.01 # manual-mode cost per sample of engaging the operator (not in the thesis;
                          # picked by hri auv calibrate, see the README)
  epsilon: 0.1            # redundancy tolerance of the pruning
  scaling: diagonal       # none: eps * |z|^2 as in the thesis; diagonal: scaled coordinates
  hold_steps: 1000        # mode hold of the offline Riccati recursion, samples (10 s)
  q_xi: 2000.0            # anti-chattering gain Q_xi (eq. 2.15)
  t_xi_s: 10.0            # anti-chattering time T_xi
  max_riccati_steps: 40   # backward steps (of hold_steps samples): 400 s of look-ahead
