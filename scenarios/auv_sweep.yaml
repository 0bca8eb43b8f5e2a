# Robustness sweep (thesis Table 2.2): the cross-current route under 27 band currents,
# widths x centres x strengths, collaborative mode. Runs go to a Dask cluster
# (local by default):  hri auv sweep scenarios/auv_sweep.yaml -o out/sweep [--workers 2]
kind: sweep
name: robustness sweep, Table 2.2
mode: collaborative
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
sweep:
  widths_m: [100.0, 200.0, 300.0]
  centers_m: [-150.0, 0.0, 150.0]
  strengths_mps: [0.1, 0.2, 0.3]
  direction: [0.0, 1.0, 0.0]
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
