"""Figures, overlays and lab reports (sits on top of models and measure)."""
