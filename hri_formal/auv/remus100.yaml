# REMUS 100 AUV: rigid-body, hydrostatic and hydrodynamic coefficients.
#
# Source: T. Prestero, "Verification of a Six-Degree of Freedom Simulation Model for the
# REMUS Autonomous Underwater Vehicle", MS thesis, MIT / WHOI, 2001.
#   - vehicle parameters: Table 2.x "REMUS parameters" (mass, weight, buoyancy, centre of
#     gravity relative to the centre of buoyancy, which is the body-frame origin) and the
#     moments of inertia of section 4 (Table 4.x "Center of gravity and moments of inertia");
#   - hydrodynamic coefficients: Table 4.13 "Final nonlinear maneuvering coefficients"
#     (the "combined" coefficients that lump added-mass Munk terms, body lift and fin lift).
# Units are SI (kg, m, s, rad, N). Coefficient names follow Prestero: X_uu is X_{u|u|},
# X_ud is X_{\dot u}, Y_uudr is Y_{uu\delta_r}, Z_uuds is Z_{uu\delta_s} and so on.
#
# Deviation from the printed table (documented in hri_formal/auv/vehicle.py):
#   Table 4.13 prints Y_{v|v|} = -1.31e3 kg/m but Z_{w|w|} = -1.31e2 kg/m for an axisymmetric
#   hull. The cross-flow integral of section 4 (0.5 rho c_dc * projected area + fin term) gives
#   about -131 kg/m, so both are set to -1.31e2 here.
#
# Sign conventions that follow from the coefficients (and are tested):
#   - stern plane delta_s > 0: Z force at the tail is negative (upward), M_uuds < 0, so the
#     nose pitches DOWN (q < 0, theta decreases) and the vehicle dives (z increases, NED).
#   - rudder delta_r > 0: Y force at the tail is positive (starboard), N_uudr < 0, so the
#     vehicle yaws to PORT (r < 0, psi decreases).
source: "Prestero (2001), MIT/WHOI MS thesis, Tables 2.x, 4.x and 4.13"
rho: 1030.0            # sea water density, kg/m^3
g: 9.81
mass: 30.48            # kg
weight: 299.0          # W, N
buoyancy: 306.0        # B, N (slightly positively buoyant)
cg: [0.0, 0.0, 0.0196] # x_g, y_g, z_g relative to the centre of buoyancy, m
cb: [0.0, 0.0, 0.0]    # x_b, y_b, z_b: body origin at the centre of buoyancy
inertia: [0.177, 3.45, 3.45]   # I_xx, I_yy, I_zz, kg m^2
length: 1.33
diameter: 0.191
x_fin: -0.638          # fin post position, m
coefficients:
  # surge
  X_uu: -1.62
  X_ud: -0.93
  X_wq: -35.5
  X_qq: -1.93
  X_vr: 35.5
  X_rr: -1.93
  # sway
  Y_vv: -131.0         # see deviation note above
  Y_rr: 0.632
  Y_uv: -28.6
  Y_vd: -35.5
  Y_rd: 1.93
  Y_ur: 5.22
  Y_wp: 35.5
  Y_pq: 1.93
  Y_uudr: 9.64
  # heave
  Z_ww: -131.0
  Z_qq: -0.632
  Z_uw: -28.6
  Z_wd: -35.5
  Z_qd: -1.93
  Z_uq: -5.22
  Z_vp: -35.5
  Z_rp: 1.93
  Z_uuds: -9.64
  # roll
  K_pp: -1.30e-3
  K_pd: -1.41e-2
  # pitch
  M_ww: 3.18
  M_qq: -188.0
  M_uw: 24.0
  M_wd: -1.93
  M_qd: -4.88
  M_uq: -2.0
  M_vp: -1.93
  M_rp: 4.86
  M_uuds: -6.15
  # yaw
  N_vv: -3.18
  N_rr: -94.0
  N_uv: -24.0
  N_vd: 1.93
  N_rd: -4.88
  N_ur: -2.0
  N_wp: -1.93
  N_pq: -4.86
  N_uudr: -6.15
propulsion:
  # Prestero models the propeller as a constant thrust X_prop = 3.86 N and torque
  # K_prop = -0.543 N m at his 1.51 m/s cruise. The thesis being reproduced needs the
  # propeller speed as an input, so thrust is T = c_T n|n| (n in rpm) with c_T fixed by
  # Prestero's cruise thrust at 1500 rpm (the REMUS 100 cruise propeller speed).
  cruise_thrust: 3.86      # N
  cruise_torque: -0.543    # N m
  cruise_rpm: 1500.0
  include_torque: false    # roll torque omitted: the thesis's model assumes phi0 = 0
limits:
  # Not tabulated by Prestero; chosen and documented here.
  fin_max_rad: 0.2618      # +-15 deg on stern planes and rudder
  rpm_min: 0.0
  rpm_max: 2400.0          # gives a top speed of about 2.5 m/s with c_T above
