# A monolayer disk of Sephadex G-50F beads drying through its periphery between
# two PTFE surfaces (Cho et al., Soft Matter 15, 4689 (2019), Materials and Methods).
# Material values are the paper's "used for modelling" values (preset sephadex-g50f:
# R_wet 67 um, S 1.30, D_wet 8.6e-7 cm^2/s, delta_wet 0.35, F_fr_hat 0.053 on PTFE).
# The packing radius and mass-transfer coefficient are illustrative, not from the
# paper: measure h (or Bi) from the shrink velocity with `labkit analyze`.
name: sephadex-g50f monolayer disk, periphery drying
description: >
  Hydrogel bead monolayer disk (R_pack = 0.8 mm) between PTFE surfaces, dried
  from its periphery at about 21 C.
material:
  preset: sephadex-g50f
geometry:
  packing_radius_um: 800
  monolayers: 1
drying:
  h_um_s: 0.9         # Bi = 8.37 in eqn:bc's convention, 30.7 in the paper's (docs/physics.md 8, 10)
substrate:
  name: PTFE
  F_fr_hat: 0.053
