# A monolayer disk of Sephadex G-50F beads drying through its periphery between
# two PTFE surfaces (Cho et al., Soft Matter 15, 4689 (2019), Materials and Methods).
# Material values are the paper's "used for modelling" values with their measured
# spreads (preset sephadex-g50f: R_wet 67 +- 12 um, S 1.30 +- 0.16,
# D_wet (8.6 +- 6.2) x 1e-7 cm^2/s, delta_wet 0.35 +- 0.11, F_fr_hat 0.053 +- 0.019 on PTFE).
# The packing radius and mass-transfer coefficient are illustrative, not from the
# paper: measure h (or Bi) from the shrink velocity with `labkit analyze`.
# Every key carries its unit; a measured value may be {value: ..., std: ...}.
# sephadex_g50f_measured.yaml takes S, R_wet, D_wet, the packing radius and Bi from the
# measurements instead (from_beads, from_analysis).
name: sephadex-g50f monolayer disk, periphery drying
description: >
  Hydrogel bead monolayer disk (R_pack = 0.8 mm) between PTFE surfaces, dried
  from its periphery at about 21 C.
material:
  preset: sephadex-g50f          # the spreads above come with the preset
geometry:
  packing_radius_um: 800         # or {value: 800, std: 20}, or from_analysis
  monolayers: 1                  # required for a prediction: f = sqrt(M) F_fr_hat / H scales as 1/H
drying:
  h_um_s: 0.9                    # Bi = 8.37 in eqn:bc's convention, 30.7 in the paper's (docs/physics.md 8, 10)
substrate:
  name: PTFE
  F_fr_hat: {value: 0.053, std: 0.019}
imaging:
  pixel_size_um: null            # null: from the file's metadata
  interval_s: null
  channel: null
analysis:                        # labkit analyze settings
  ring: 0.9
  close_px: 2
beads:                           # labkit beads settings for the bead property measurement
  radius_range_um: [30, 110]
uncertainty:
  samples: 2000
  seed: 0
