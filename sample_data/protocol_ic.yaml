# The material of the bundled sample stack ic.tif (made by make_sample_data.py):
# the DEM run that rendered it, at the paper's Fig. 4 DEM parameters with the
# Sephadex G-50F bead size and diffusivity. DEM regime: IC.
name: sample data ic (DEM, Fig. 4 parameters, Bi 20, F_fr 0.05)
material:
  preset: sephadex-g50f
  S: 1.4
  delta_wet: 0.22
geometry:
  packing_radius_um: 856     # 187 beads of 67 um in a hexagonal disk (area-equivalent radius)
  monolayers: 1
  M: 187
drying:
  Bi: 20
substrate:
  F_fr_hat: 0.05
analysis:
  # at 9 px per bead radius the broken bonds lie inside the 0.9 R ring and open
  # 1-5 px gaps (sample_data/README.md): look at 0.85 R and close only 1 px gaps
  ring: 0.85
  close_px: 1
beads:
  radius_range_um: [40, 110]
