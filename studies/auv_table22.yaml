# Robustness sweep of thesis Table 2.2 as a study: the cross-current route under 27 band
# currents (widths x centres x strengths along +y), collaborative mode, each current one case.
#   hri sweep studies/auv_table22.yaml --out out/table22 [--scheduler tcp://host:8786]
name: robustness sweep, Table 2.2
kind: auv
base: ../scenarios/auv_crosscurrent.yaml
vary:
  current.width_m: [100.0, 200.0, 300.0]
  current.center_x_m: [-150.0, 0.0, 150.0]
  current.velocity_mps: [[0.0, 0.1, 0.0], [0.0, 0.2, 0.0], [0.0, 0.3, 0.0]]
