# The DEM parameters of the paper's Fig. 4 (delta_wet = 0.22, M = 187) as a
# protocol, with the Sephadex G-50F bead size and diffusivity; Bi and the friction
# given directly. Exact values (no spreads): a model point, not an experiment.
name: paper Fig. 4 DEM parameters
material:
  preset: sephadex-g50f
  S: 1.4
  delta_wet: 0.22
geometry:
  packing_radius_um: 856         # 187 beads of 67 um in a hexagonal disk
  monolayers: 1
  M: 187
drying:
  Bi: 20
substrate:
  F_fr_hat: 0.003
