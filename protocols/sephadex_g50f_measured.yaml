# The disk of sephadex_g50f_disk.yaml with this experiment's measurements feeding the
# prediction (issue 14): the bead properties from `labkit beads` (pass --beads BEADS),
# the packing radius and the Biot number from `labkit analyze` (pass --analysis OUT).
# No drying section: Bi is what the experiment measures (the analysis' designated
# biot.Bi with its 95 % interval). delta_wet comes from the preset and F_fr_hat from
# the substrate. The uncertainty of a measured bead property is the standard error of
# the packing's mean, not the bead-to-bead spread (docs/physics.md 18).
name: sephadex-g50f monolayer disk, measured inputs
material:
  preset: sephadex-g50f
  S: from_beads
  R_wet_um: from_beads
  D_wet_cm2_s: from_beads
geometry:
  packing_radius_um: from_analysis
  monolayers: 1                  # required for a prediction: f = sqrt(M) F_fr_hat / H scales as 1/H
substrate:
  name: PTFE
  F_fr_hat: {value: 0.053, std: 0.019}
imaging:
  pixel_size_um: null
  interval_s: null
  # t_wet_s: from_analysis       # the time of the wet state, once the analysis records t_wet_s
uncertainty:
  samples: 2000
  seed: 0
