"""Models of a drying packing: continuum (series and numerical) and criteria."""
