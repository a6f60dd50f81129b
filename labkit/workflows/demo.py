"""``labkit demo``: the main job end to end on the bundled sample data (beads, analyze, predict, simulate, report)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["DemoResult", "demo", "sample_data_dir"]


def sample_data_dir() -> Path:
    """The bundled ``sample_data/`` folder: beside the package in a clone, else the installed copy.

    Raises
    ------
    InputFileError
        Neither is found.

    Examples
    --------
    >>> (sample_data_dir() / "protocol.yaml").is_file()
    True
    """
    import sys

    from labkit.errors import InputFileError

    here = Path(__file__).resolve().parents[2]
    for cand in (here / "sample_data", Path(sys.prefix) / "share" / "labkit" / "sample_data",
                 Path.cwd() / "sample_data"):
        if (cand / "protocol.yaml").is_file() and (cand / "swelling.tif").is_file():
            return cand
    raise InputFileError("the bundled sample_data/ folder was not found: reinstall labkit (pip install .) from a "
                         "clone of the repository.")


@dataclass(frozen=True)
class DemoResult:
    """What the demo wrote and found.

    Attributes
    ----------
    out : Path
        The demo folder: ``beads/``, ``analysis/``, ``prediction.json``,
        ``state_diagram.png``, ``dem/`` and ``report/``.
    predicted, observed, dem : str
        The regime predicted (most probable), observed in the time-lapse and given by the DEM.
    wall_s : float
        The time it took, s.
    """

    out: Path
    predicted: str
    observed: str
    dem: str | None
    wall_s: float


def demo(out="labkit_demo", *, regime="rc", overwrite=False, progress=None) -> DemoResult:
    """Run the main job on the bundled sample data into ``out``, written as a whole at the end.

    Parameters
    ----------
    out : str or Path
        The demo folder.
    regime : {"nc", "rc", "ic"}
        Which bundled drying time-lapse to analyse.
    overwrite : bool
        Replace an existing demo folder as a whole.
    progress : callable, optional
        Called with a message before each of the five steps.

    Returns
    -------
    DemoResult

    Raises
    ------
    ParameterError
        An unknown regime, or ``out`` holds outputs and ``overwrite`` is False.
    """
    from labkit._atomic import atomic_folder, check_output_folder
    from labkit.errors import ParameterError
    from labkit.protocol import load_protocol
    from labkit.workflows.analysis import analyze
    from labkit.workflows.beadsizing import size_beads
    from labkit.workflows.dem import simulate
    from labkit.workflows.prediction import predict
    from labkit.workflows.report import report

    if regime not in ("nc", "rc", "ic"):
        raise ParameterError(f"regime must be 'nc', 'rc' or 'ic', got {regime!r}.")
    say = progress or (lambda msg: None)
    data = sample_data_dir()
    check_output_folder(out, overwrite=overwrite)
    proto_file = data / f"protocol_{regime}.yaml"
    base = load_protocol(proto_file)
    # what a lab does: S from its beads, Bi from its time-lapse (the protocol keeps the rest)
    proto = base.model_copy(update={"material": base.material.model_copy(update={"S": "from_beads"}),
                                    "drying": None})
    t0 = time.perf_counter()
    with atomic_folder(out, overwrite=overwrite) as tmp:
        say(f"[1/5] bead sizing and swelling fits: {data / 'swelling.tif'}")
        size_beads(data / "swelling.tif", radius_range_um=(40.0, 110.0)).write(tmp / "beads")
        say(f"[2/5] drying time-lapse: {data / (regime + '.tif')}")
        analyze(data / f"{regime}.tif", protocol=base, workers=2).write(tmp / "analysis")
        say("[3/5] prediction with uncertainty, from the measured S (beads) and Bi (time-lapse)")
        pred = predict(protocol=proto, analysis=tmp / "analysis", beads=tmp / "beads")
        pred._write_into(tmp)
        from labkit.plot.diagrams import save_figure

        save_figure(pred.plot_state_diagram(), tmp / "state_diagram.png")
        say("[4/5] DEM at the measured state (S, Bi, delta_wet, f)")
        i = pred.inputs
        run = simulate(pred.point.S, pred.point.Bi, pred.point.delta_wet, M=round(i["M"]), F_fr=i["F_fr_hat"],
                       H=i["H"], n_frames=30)
        run.write(tmp / "dem")
        say("[5/5] report")
        r = report(tmp / "analysis", protocol=proto, beads=tmp / "beads", dem_dir=tmp / "dem", out=tmp / "report")
    v = r.verdict
    return DemoResult(Path(out), pred.most_probable, v["observed"], v.get("dem"), time.perf_counter() - t0)
