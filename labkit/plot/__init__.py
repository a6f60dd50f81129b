"""Figures (sits on top of models and measure); every function returns or draws a matplotlib figure.

- :mod:`labkit.plot.diagrams`: state diagrams of the criteria (Fig. 4, Fig. 5a);
- :mod:`labkit.plot.report_figures`: the report's figures, the model predictions of
  :mod:`labkit.inference.predictions` overlaid on an analysed experiment (Fig. 2, 3a, 5b-c);
- :mod:`labkit.plot.dem_render`: frames, montages and movies of DEM runs;
- :mod:`labkit.plot.fem`: the finite-element field of a pre-cracked disk (Fig. 6a);
- :mod:`labkit.plot.overlays`: annotated frames of an analysis;
- :mod:`labkit.plot.beads_plots`: bead detections and swelling fits.

matplotlib is imported inside the functions, so importing this package is cheap.
"""
