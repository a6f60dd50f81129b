# The material of the bundled sample stacks (the DEM runs of make_sample_data.py):
# the paper's Fig. 4 DEM parameters with the Sephadex G-50F bead size and diffusivity.
name: sample data (DEM, Fig. 4 parameters)
material:
  preset: sephadex-g50f
  S: 1.4
  delta_wet: 0.22
geometry:
  packing_radius_um: 856     # 187 beads of 67 um in a hexagonal disk (M below)
  monolayers: 1
  M: 187
drying:
  Bi: 20
substrate:
  F_fr_hat: 0.003
analysis:
  # at 9 px per bead radius the broken bonds of rc.tif lie inside the 0.9 R ring and open
  # 1-2 px gaps (sample_data/README.md): look at 0.85 R and close only 1 px gaps
  ring: 0.85
  close_px: 1
beads:
  radius_range_um: [40, 110]
