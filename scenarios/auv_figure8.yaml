# Autonomous LQR waypoint following on a 3-D figure eight with depth changes (thesis
# Figs. 2.2-2.3): x = 200 sin t, y = 100 sin 2t, z = 10 + 6 sin t, 16 waypoints.
kind: figure8
name: figure eight, Figs. 2.2-2.3
mode: auto
waypoints:
  - [76.54, 70.71, 12.3]
  - [141.42, 100.0, 14.24]
  - [184.78, 70.71, 15.54]
  - [200.0, 0.0, 16.0]
  - [184.78, -70.71, 15.54]
  - [141.42, -100.0, 14.24]
  - [76.54, -70.71, 12.3]
  - [0.0, -0.0, 10.0]
  - [-76.54, 70.71, 7.7]
  - [-141.42, 100.0, 5.76]
  - [-184.78, 70.71, 4.46]
  - [-200.0, 0.0, 4.0]
  - [-184.78, -70.71, 4.46]
  - [-141.42, -100.0, 5.76]
  - [-76.54, -70.71, 7.7]
  - [-0.0, -0.0, 10.0]
start: {x: 0.0, y: 0.0, z: 10.0, psi_deg: 30.0, u: 0.0}
radius_m: 5.0
max_time_s: 1500.0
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
  engagement_weight: 0.1  # manual-mode cost per sample of engaging the operator (not in the thesis)
  epsilon: 0.1            # redundancy tolerance of the pruning
  scaling: diagonal       # none: eps * |z|^2 as in the thesis; diagonal: scaled coordinates
  hold_steps: 1000        # mode hold of the offline Riccati recursion, samples (10 s)
  q_xi: 2000.0            # anti-chattering gain Q_xi (eq. 2.15)
  t_xi_s: 10.0            # anti-chattering time T_xi
  max_riccati_steps: 40   # backward steps (of hold_steps samples): 400 s of look-ahead
