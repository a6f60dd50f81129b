# The material of the bundled sample stacks (the DEM runs of make_sample_data.py):
# the paper's Fig. 4 DEM parameters with the Sephadex G-50F bead size and diffusivity.
name: sample data (DEM, Fig. 4 parameters)
material:
  preset: sephadex-g50f
  S: 1.4
  delta_wet: 0.22
geometry:
  packing_radius_um: 856
  monolayers: 1
drying:
  Bi: 20
substrate:
  F_fr_hat: 0.003
