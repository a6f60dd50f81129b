"""Measurements on images: packing outline, fluorescence gradient, cracks, Biot number."""
