"""Synthetic microscope frames with known truth, for round-trip tests and sample data."""

from labkit.synth.disk import Crack, render_beads, render_dem_frames, render_disk

__all__ = ["Crack", "render_beads", "render_dem_frames", "render_disk"]
