# The same disk dried in an air-flow test cell: the drying rate is set by the air
# flow, and h comes from the cell's calibration (h measured at several flows, e.g.
# from the shrink velocity of calibration disks with `labkit analyze`).
# THE CALIBRATION BELOW IS ILLUSTRATIVE, not from the paper: replace it with yours.
name: sephadex-g50f disk in an air-flow cell (illustrative calibration)
material:
  preset: sephadex-g50f
geometry:
  packing_radius_um: {value: 800, std: 25}
  monolayers: 1
drying:
  air_flow:
    flow_ml_min: {value: 200, std: 10}
    calibration:                 # interpolated log-log between the points
      flow_ml_min: [50, 100, 200, 400, 800]
      h_um_s: [0.25, 0.45, 0.8, 1.4, 2.4]
substrate:
  name: PTFE
  F_fr_hat: {value: 0.053, std: 0.019}
