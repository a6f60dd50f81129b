"""Synthetic microscope frames with known truth, for round-trip tests and sample data."""

from labkit.synth.disk import Crack, dem_frames_at, outline_circle, render_beads, render_dem_frames, render_disk

__all__ = ["Crack", "dem_frames_at", "outline_circle", "render_beads", "render_dem_frames", "render_disk"]
