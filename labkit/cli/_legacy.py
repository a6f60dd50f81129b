"""Commands not yet moved into their own modules (private; being emptied)."""

from __future__ import annotations

import json
import math
import sys

import click

from labkit import __version__
from labkit._json import finite_or_none as _finite_or_none
from labkit._json import json_clean as _json_clean
from labkit.errors import InputFileError, ParameterError

_INF_NOTE = "Infinite borders (no such border at this point) are null in --json output."


def _fmt_ratio(value, border):
    if not math.isfinite(border):
        return "   -   "
    return f"x{value / border:.3g}"


def _describe(pred, source: str) -> str:
    lines = [
        f"Predicted regime: {pred.regime}  ({pred.controlling})",
        "",
        f"  S = {pred.S:.4g}   Bi = {pred.Bi:.4g}   delta_wet = {pred.delta_wet:.4g}   f = {pred.f:.4g}",
    ]
    if source:
        lines.append(f"  from {source}")
    lines += ["", "  border   value      point / border   meaning"]
    rows = [
        ("S_NC", pred.S_NC, pred.S, "S above it: beads can separate past their precompression"),
        ("S_IC", pred.S_IC, pred.S, "S above it: friction breaks the packing into clusters"),
        ("Bi_RC", pred.Bi_RC, pred.Bi, "Bi above it: cracks open (RC)"),
        ("Bi_IC", pred.Bi_IC, pred.Bi, "Bi above it: cracks do not self-close (IC)"),
    ]
    for name, border, value, meaning in rows:
        shown = f"{border:.4g}" if math.isfinite(border) else "inf"
        lines.append(f"  {name:<7}  {shown:<9}  {_fmt_ratio(value, border):<15}  {meaning}")
    return "\n".join(lines)


@click.command()
@click.option("--S", "S", type=float, help="Shrink ratio R_wet / R_dry (> 1).")
@click.option("--Bi", "Bi", type=float, help="Biot number (paper's convention, >= 0).")
@click.option("--delta-wet", type=float, help="Wet precompression over bead radius, in (0, 2).")
@click.option("--f", "f", type=float, help="Friction parameter sqrt(M) F_fr_hat / H (>= 0).")
@click.option("--protocol", type=click.Path(dir_okay=False), help="Protocol YAML (see protocols/).")
@click.option("--material", help="Material preset, e.g. sephadex-g50f.")
@click.option("--packing-radius-um", type=float, help="Packing radius at the wet state, um.")
@click.option("--h-um-s", type=float, help="Mass-transfer coefficient of the periphery, um/s.")
@click.option("--F-fr", "F_fr", type=float, help="Bead friction threshold F_fr_hat (default: the material's).")
@click.option("--monolayers", type=float, default=None, help="Number of monolayers H (default 1).")
@click.option("--json", "as_json", is_flag=True, help="Print a JSON object. " + _INF_NOTE)
@click.option("--plot", type=click.Path(dir_okay=False), help="Write the state diagram with the point (PNG/PDF/SVG).")
@click.option("--plot-3d", type=click.Path(dir_okay=False), help="Write the 3-D diagram of Fig. 5a with the point.")
@click.option("--mc", "mc", type=int, default=None,
              help="Monte Carlo samples over the protocol's uncertainties (default: the protocol's, 2000; 0: off).")
@click.option("--analysis", "analysis_dir", type=click.Path(exists=True, file_okay=False),
              help="A labkit analyze folder: its measured wet packing radius replaces the protocol's.")
@click.option("--target", type=click.Choice(["NC", "RC", "IC"]), help="Inverse question: the regime wanted.")
@click.option("--solve", type=click.Choice(["packing_radius_um", "h_um_s", "Bi"]),
              help="With --target: the input to scan for it (the others at the protocol's values).")
@click.option("--range", "solve_range", nargs=2, type=float, help="With --solve: the range to scan, LO HI.")
def predict(S, Bi, delta_wet, f, protocol, material, packing_radius_um, h_um_s, F_fr, monolayers,
            as_json, plot, plot_3d, mc, analysis_dir, target, solve, solve_range):
    """Predict the crack regime (NC, RC or IC) before an experiment.

    Give the four state variables (--S --Bi --delta-wet --f), or a --protocol
    file, or a --material preset with --packing-radius-um, --h-um-s (or --Bi),
    and optionally --F-fr and --monolayers. State variables given beside a
    protocol or material override the derived ones.
    """
    from labkit.models import criteria
    from labkit.params import get_material, state_variables

    source = ""
    derived = None
    if protocol is not None and material is not None:
        raise ParameterError("give either --protocol or --material, not both.")
    proto = None
    measured_R = None
    if analysis_dir is not None:
        if protocol is None:
            raise ParameterError("--analysis needs --protocol (the material and drying of that experiment).")
        measured_R = _analysis_radius_um(analysis_dir)
    if (target is None) != (solve is None):
        raise ParameterError("--target and --solve go together: the regime wanted and the input to scan.")
    if (target or mc) and protocol is None:
        raise ParameterError("--mc, --target and --solve need --protocol (the inputs and their uncertainties).")
    if protocol is not None:
        from labkit.protocol import load_protocol

        proto = load_protocol(protocol)
        derived = proto.state(measured_R)
        source = f"protocol {protocol}"
    elif material is not None:
        if packing_radius_um is None:
            raise ParameterError("--material needs --packing-radius-um (the wet packing radius in um).")
        derived = state_variables(
            get_material(material), packing_radius_um=packing_radius_um,
            h_um_s=h_um_s, Bi=None if h_um_s is not None else Bi,
            F_fr_hat=F_fr, monolayers=1.0 if monolayers is None else monolayers,
        )
        source = f"material {material}"
    elif any(v is not None for v in (packing_radius_um, h_um_s, F_fr, monolayers)):
        raise ParameterError("--packing-radius-um, --h-um-s, --F-fr and --monolayers need --material or --protocol.")
    if derived is not None:
        source += (f" (R_pack = {derived.packing_radius_um:g} um, M = {derived.M:.1f} beads, "
                   f"H = {derived.H:g}, F_fr_hat = {derived.F_fr_hat:g}"
                   + (f", h = {derived.h_um_s:g} um/s, Bi_continuum = h R_pack / D_wet = {derived.Bi_continuum:.4g}"
                      if derived.h_um_s is not None else "") + ")")
        S = derived.S if S is None else S
        Bi = derived.Bi if Bi is None else Bi
        delta_wet = derived.delta_wet if delta_wet is None else delta_wet
        f = derived.f if f is None else f
    missing = [n for n, v in (("--S", S), ("--Bi", Bi), ("--delta-wet", delta_wet), ("--f", f)) if v is None]
    if missing:
        raise ParameterError(
            f"missing {', '.join(missing)}: give all four state variables, a --protocol, or a --material "
            "with --packing-radius-um and --h-um-s."
        )
    pred = criteria.predict(S, Bi, delta_wet, f)
    mc_res = solve_res = None
    if proto is not None:
        from labkit import uncertainty

        n_mc = proto.uncertainty.samples if mc is None else mc
        if n_mc:
            mc_res = uncertainty.predict_mc(proto, n=n_mc, packing_radius_um=measured_R)
        if target is not None:
            lo, hi = solve_range if solve_range else (None, None)
            solve_res = uncertainty.solve_for(proto, target, solve, lo=lo, hi=hi, packing_radius_um=measured_R)

    if plot or plot_3d:
        import matplotlib

        matplotlib.use("Agg")
        from labkit.plot import diagrams

        inputs = (protocol,) if protocol else ()
        if plot:
            fig = diagrams.state_diagram(
                pred.delta_wet, pred.f,
                S_range=(1.0, max(2.0, 1.1 * pred.S)),
                Bi_range=(min(1e-2, pred.Bi / 3) if pred.Bi > 0 else 1e-2, max(1e3, 3 * pred.Bi)),
                point={"S": pred.S, "Bi": max(pred.Bi, 1e-12), "label": f"this packing: {pred.regime}"},
            )
            diagrams.save_figure(fig, plot, inputs=inputs)
        if plot_3d:
            fig = diagrams.state_diagram_3d(
                pred.delta_wet, S_range=(1.0, max(2.0, 1.1 * pred.S)),
                f_range=(0.0, max(2.0, 1.2 * pred.f)),
                point={"S": pred.S, "Bi": max(pred.Bi, 1e-12), "f": pred.f},
            )
            diagrams.save_figure(fig, plot_3d, inputs=inputs)

    if as_json:
        out = {k: _finite_or_none(v) for k, v in pred.to_dict().items()}
        out["labkit_version"] = __version__
        if derived is not None:
            out["inputs"] = {k: _finite_or_none(v) for k, v in derived.to_dict().items()}
            out["source"] = source
        if mc_res is not None:
            out["monte_carlo"] = {k: v for k, v in mc_res.items() if k != "point"}
        if solve_res is not None:
            out["solve"] = {k: v for k, v in solve_res.items() if k not in ("grid", "regime")}
        click.echo(json.dumps(_json_clean(out), indent=2, allow_nan=False))
    else:
        click.echo(_describe(pred, source))
        if mc_res is not None:
            click.echo("\n" + _describe_mc(mc_res))
        if solve_res is not None:
            click.echo("\n" + _describe_solve(solve_res))
        if plot:
            click.echo(f"\n  state diagram written to {plot}")
        if plot_3d:
            click.echo(f"  3-D diagram written to {plot_3d}")


def _analysis_radius_um(analysis_dir):
    """The wet packing radius (um) that ``labkit analyze`` wrote to ANALYSIS/summary.json."""
    from pathlib import Path

    p = Path(analysis_dir) / "summary.json"
    try:
        R = json.loads(p.read_text())["packing_radius_wet_um"]
    except (OSError, ValueError, KeyError) as exc:
        raise ParameterError(f"{p} is not a labkit analyze summary ({exc}); run labkit analyze -o "
                             f"{analysis_dir} first.") from None
    if R is None or not R > 0:
        raise ParameterError(f"{p} holds no measured packing radius; check the analysis.")
    return float(R)


def _describe_mc(r) -> str:
    P = r["P"]
    lines = [f"Monte Carlo over the measured spreads ({r['n']} draws, seed {r['seed']}):",
             f"  P(NC) = {P['NC']:.2f}   P(RC) = {P['RC']:.2f}   P(IC) = {P['IC']:.2f}",
             "  95 % ranges: " + ", ".join(f"{k} {v[0]:.3g}-{v[2]:.3g}" for k, v in r["state_ci95"].items())]
    if r["sensitivity"]:
        lines.append("  inputs that matter most (if that input alone were exact: share of draws whose regime "
                     f"changes; P({r['point']['regime']}), the point's regime):")
        for e in r["sensitivity"]:
            lines.append(f"    {e['input']:<18} {e['value']:.3g} +- {e['std']:.2g}:  {e['changed']:.0%} change; "
                         f"P -> {e['P_point_fixed']:.2f} ({e['gain']:+.2f}); rank correlation {e['spearman']:+.2f}")
    lines += [f"  note: {n}" for n in r.get("notes", [])]
    return "\n".join(lines)


def _describe_solve(r) -> str:
    iv = r["intervals"]
    span = "; ".join(f"{a:.4g} to {b:.4g}" for a, b in iv) if iv else "nowhere"
    return (f"Inverse: the protocol is {r['target']} for {r['variable']} from {span} "
            f"(scanned {r['range'][0]:.4g} to {r['range'][1]:.4g}, other inputs at their values).")


def _write_csv(path, df, *, inputs=()):
    from labkit._atomic import atomic_path

    with atomic_path(path, inputs=inputs) as tmp:
        df.to_csv(tmp, index=False)


def _write_png(path, rgb, *, inputs=()):
    import cv2

    from labkit._atomic import atomic_path

    with atomic_path(path, inputs=inputs) as tmp:
        if not cv2.imwrite(str(tmp), rgb[..., ::-1]):
            raise OSError(f"cannot write {path}")


@click.command()
@click.option("--mass-g", type=float, required=True, help="Mass of the packing, g.")
@click.option("--angle-deg", type=float, required=True, help="Tilt angle at which it began to slide, degrees.")
@click.option("--contact-area-mm2", type=float, required=True, help="Contact area with the surface, mm^2.")
@click.option("--bead-radius-um", type=float, required=True, help="Wet bead radius, um.")
@click.option("--json", "as_json", is_flag=True)
def friction(mass_g, angle_deg, contact_area_mm2, bead_radius_um, as_json):
    """Bead friction threshold F_fr_hat from a tilt test (Materials and Methods)."""
    from labkit.params import friction_from_tilt

    f = float(friction_from_tilt(mass_g, angle_deg, contact_area_mm2, bead_radius_um))
    click.echo(json.dumps({"F_fr_hat": f}) if as_json else f"F_fr_hat = {f:.4g}")


@click.command()
@click.argument("bridge_lengths_um", nargs=-1, type=float, required=True)
@click.option("--bead-radius-um", type=float, required=True, help="Wet bead radius, um.")
@click.option("--json", "as_json", is_flag=True)
def precompression(bridge_lengths_um, bead_radius_um, as_json):
    """delta_wet from measured bridge lengths 2a (um), eqn:capbridgeradius: delta_hat = 2 (a/R)^2."""
    from labkit.params import precompression_from_bridges

    mean, std, vals = precompression_from_bridges(list(bridge_lengths_um), bead_radius_um)
    if as_json:
        click.echo(json.dumps({"delta_wet": {"mean": mean, "std": std}, "n": len(vals)}))
    else:
        click.echo(f"delta_wet = {mean:.4g} +- {std:.2g} (n = {len(vals)})")


@click.command()
@click.argument("analysis_dir", type=click.Path(exists=True, file_okay=False))
@click.option("--protocol", type=click.Path(exists=True, dir_okay=False), required=True,
              help="The protocol of the experiment (material, drying, friction).")
@click.option("--beads", "beads_dir", type=click.Path(exists=True, file_okay=False),
              help="A labkit beads folder with the bead property measurement.")
@click.option("--mc", "mc", type=int, default=None, help="Monte Carlo samples (default: the protocol's; 0: off).")
@click.option("--no-dem", is_flag=True, help="Skip the DEM run at the experiment's inputs.")
@click.option("--dem", "dem_dir", type=click.Path(exists=True, file_okay=False),
              help="A labkit simulate folder at the experiment's state, used instead of a new DEM run.")
@click.option("--no-pdf", is_flag=True, help="Write only the HTML.")
@click.option("-o", "--out", "out", type=click.Path(file_okay=False), required=True, help="Output folder OUT/.")
@click.option("--overwrite", is_flag=True, help="Replace an earlier report in OUT/.")
def report(analysis_dir, protocol, beads_dir, mc, no_dem, dem_dir, no_pdf, out, overwrite):
    """Lab report of an analysed experiment: OUT/report.html (self-contained) and OUT/report.pdf.

    Predicted regime (with Monte Carlo probabilities) against the observed one, the DEM at the same
    inputs, model overlays (Fig. 2, 3a, 5b-c), the frame montage, methods and provenance.
    """
    from pathlib import Path

    from labkit.workflows.report import build_report

    out = Path(out)
    if (out / "report.html").exists() and not overwrite:
        raise ParameterError(f"{out}/report.html exists: choose another -o folder or pass --overwrite.")
    if mc is not None and mc != 0 and not 100 <= mc <= 1_000_000:
        raise ParameterError(f"--mc must be 0 (off) or 100 to 1e6 samples, got {mc}.")
    if no_dem and dem_dir:
        raise ParameterError("--no-dem and --dem exclude each other.")
    res = build_report(analysis_dir, protocol, out, beads_dir=beads_dir, dem=not no_dem, dem_dir=dem_dir,
                       mc_samples=mc, pdf=not no_pdf, progress=lambda m: click.echo(f"  {m} ...", err=True))
    v = res["verdict"]
    pdf = f" and {res['pdf']} ({res['pdf_engine']})" if res["pdf"] else ""
    click.echo(f"predicted {v['predicted']}, observed {v['observed']}"
               + (f", DEM {v['dem']}" if v["dem"] else "") + f"; wrote {res['html']}{pdf}")


@click.command()
@click.option("-o", "--out", "out", type=click.Path(file_okay=False), default="labkit_demo", show_default=True,
              help="Output folder.")
@click.option("--regime", type=click.Choice(["nc", "rc", "ic"]), default="rc", show_default=True,
              help="Which bundled drying time-lapse to analyse.")
@click.option("--overwrite", is_flag=True, help="Replace an earlier demo in OUT/.")
@click.pass_context
def demo(ctx, out, regime, overwrite):
    """The main job end to end on the bundled sample_data/: beads -> analyze -> predict -> simulate -> report.

    Writes OUT/beads/, OUT/analysis/, OUT/prediction.json and OUT/state_diagram.png, OUT/dem/ and
    OUT/report/report.html (+ report.pdf).
    """
    import time as _time
    from pathlib import Path

    from labkit._atomic import write_text

    data = _sample_data_dir()
    out = Path(out)
    if (out / "report" / "report.html").exists() and not overwrite:
        raise ParameterError(f"{out}/report/report.html exists: choose another -o folder or pass --overwrite.")
    proto = data / "protocol.yaml"
    t0 = _time.perf_counter()
    click.echo(f"[1/5] bead sizing and swelling fits: {data / 'swelling.tif'}", err=True)
    from labkit.cli.beads import beads

    ctx.invoke(beads, stack=str(data / "swelling.tif"), pixel_size_um=None, interval_s=None,
               radius_range=(40.0, 110.0), polarity="auto", edge="auto", flatten_um=None, channel=None,
               direction="auto", out=str(out / "beads"), overwrite=True)
    click.echo(f"[2/5] drying time-lapse: {data / (regime + '.tif')}", err=True)
    from labkit.cli.analyze import analyze

    ctx.invoke(analyze, stack=str(data / f"{regime}.tif"), pixel_size_um=None, interval_s=None, protocol=str(proto),
               channel=None, polarity=None, ring=None, split=None, close_px=None, min_crack_deg=None, workers=2,
               n_overlays=12, out=str(out / "analysis"), overwrite=True)
    click.echo("[3/5] prediction with uncertainty", err=True)
    from labkit import uncertainty
    from labkit.protocol import load_protocol

    p = load_protocol(proto)
    R = _analysis_radius_um(out / "analysis")
    mc = uncertainty.predict_mc(p, packing_radius_um=R)
    write_text(out / "prediction.json", json.dumps(_json_clean(mc), indent=1) + "\n")
    click.echo("[4/5] DEM at the protocol's state (S, Bi, delta_wet, f)", err=True)
    st = p.state(R)
    from labkit.cli.simulate import simulate

    ctx.invoke(simulate, S=st.S, Bi=st.Bi, delta_wet=st.delta_wet, M=round(st.M), F_fr=st.F_fr_hat, H=st.H,
               polydispersity=0.0, seed=0, transport="paper", n_frames=30, out=str(out / "dem"), movie=False,
               as_json=False, overwrite=True, hole_radius=0.0, hole_rate=0.0)
    click.echo("[5/5] report", err=True)
    ctx.invoke(report, analysis_dir=str(out / "analysis"), protocol=str(proto), beads_dir=str(out / "beads"),
               mc=None, no_dem=False, dem_dir=str(out / "dem"), no_pdf=False, out=str(out / "report"),
               overwrite=True)
    click.echo(f"demo done in {_time.perf_counter() - t0:.0f} s: open {out / 'report' / 'report.html'}")


def _sample_data_dir():
    """The bundled sample_data/ folder (beside the package in a clone, or the installed copy)."""
    from pathlib import Path

    for cand in (Path(__file__).resolve().parents[1] / "sample_data", Path(sys.prefix) / "share" / "labkit" /
                 "sample_data", Path.cwd() / "sample_data"):
        if (cand / "protocol.yaml").is_file() and (cand / "swelling.tif").is_file():
            return cand
    raise InputFileError("the bundled sample_data/ folder was not found: run labkit demo from a clone of the "
                         "repository (or install it from one).")


_AXIS_HELP = "a list 1.2,1.4 (grid) or a range LO:HI (with --samples)"


@click.command()
@click.option("--S", "S", required=True, help=f"Shrink ratios: {_AXIS_HELP}.")
@click.option("--Bi", "Bi", required=True, help=f"Biot numbers (the paper's): {_AXIS_HELP}; ranges log-uniform.")
@click.option("--delta-wet", required=True, help=f"Wet precompressions: {_AXIS_HELP}.")
@click.option("--f", "f", default=None, help=f"Friction parameters f = sqrt(M) F_fr / H: {_AXIS_HELP}.")
@click.option("--F-fr", "F_fr", default=None, help=f"Bead friction thresholds (instead of --f): {_AXIS_HELP}.")
@click.option("--M", "M", default="187", show_default=True, help="Bead counts (hexagonal disks), a list.")
@click.option("--H", "H", default="1", show_default=True, help="Monolayers, a list.")
@click.option("--polydispersity", type=float, default=0.0, show_default=True, help="Relative spread of wet radii.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random radii and of the sampling.")
@click.option("--transport", type=click.Choice(["paper", "continuum"]), default="paper", show_default=True)
@click.option("--samples", type=int, default=None, help="Number of points over the ranges.")
@click.option("--sampling", type=click.Choice(["lhs", "random"]), default="lhs", show_default=True,
              help="Latin hypercube or uniform random sampling of the ranges.")
@click.option("--workers", type=int, default=2, show_default=True, help="Processes of the embedded Dask cluster.")
@click.option("--scheduler", default=None, help="Address of an existing Dask scheduler (tcp://host:8786) instead.")
@click.option("--retry-failed", is_flag=True, help="Run again the runs stored as failed.")
@click.option("-o", "--out", "out", type=click.Path(file_okay=False), required=True, help="Output folder SWEEP/.")
def sweep(S, Bi, delta_wet, f, F_fr, M, H, polydispersity, seed, transport, samples, sampling, workers, scheduler,
          retry_failed, out):
    """Run a DEM parameter sweep on Dask; resumable (finished runs are skipped).

    Writes SWEEP/results.parquet (one row per run), SWEEP/sweep.json (the command's inputs),
    SWEEP/agreement.json and SWEEP/state_diagram.png.
    """
    from pathlib import Path

    from labkit._atomic import write_text
    from labkit.workflows.sweep import agreement, build_runs, check_runs, parse_axis, run_sweep

    axes = {"S": parse_axis("S", S), "Bi": parse_axis("Bi", Bi), "delta_wet": parse_axis("delta_wet", delta_wet),
            "M": parse_axis("M", M), "H": parse_axis("H", H)}
    if f is not None:
        axes["f"] = parse_axis("f", f)
    if F_fr is not None:
        axes["F_fr"] = parse_axis("F_fr", F_fr)
    if samples is not None and samples < 1:
        raise ParameterError(f"--samples must be at least 1, got {samples}.")
    runs = build_runs(axes, samples=samples, seed=seed, sampling=sampling,
                      options={"polydispersity": polydispersity, "seed": seed, "transport": transport})
    check_runs(runs)
    if scheduler is None and workers < 1:
        raise ParameterError(f"--workers must be at least 1, got {workers}.")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    spec = {"labkit_version": __version__, "axes": {k: list(v) for k, v in axes.items()}, "samples": samples,
            "sampling": sampling, "seed": seed, "polydispersity": polydispersity, "transport": transport,
            "n_runs": len(runs), "command": " ".join(sys.argv)}
    history = []
    if (out / "sweep.json").is_file():                                   # every command run into OUT, in order
        try:
            old = json.loads((out / "sweep.json").read_text())
            history = old.get("history", [old])
        except ValueError:
            history = []
    write_text(out / "sweep.json", json.dumps(_json_clean({**spec, "history": [*history, spec]}), indent=2) + "\n")
    click.echo(f"{len(runs)} runs; results in {out}/results.parquet", err=True)
    df = run_sweep(runs, out, workers=workers, scheduler=scheduler, retry_failed=retry_failed)
    ag = agreement(df)
    ok = df[df.status == "ok"]
    ag.update({"n_runs": len(df), "n_failed": int((df.status != "ok").sum()),
               "regimes": {r: int((ok.regime == r).sum()) for r in ("NC", "RC", "IC")}})
    write_text(out / "agreement.json", json.dumps(_json_clean(ag), indent=2) + "\n")
    if len(ok) and transport == "paper":
        import matplotlib

        matplotlib.use("Agg")
        from labkit.plot.diagrams import dem_state_diagrams, save_figure

        save_figure(dem_state_diagrams(df), out / "state_diagram.png")
    far = "n/a" if ag["agree_far"] is None else f"{ag['agree_far']:.0%} of {ag['n_far']}"
    allr = "n/a" if ag["agree"] is None else f"{ag['agree']:.0%} of {ag['n']}"
    click.echo(f"{len(df)} runs ({ag['n_failed']} failed): DEM regime = predict_regime for {allr} runs, "
               f"{far} away from the borders; outputs in {out}/")


@click.command("fit-criteria")
@click.argument("sweep_dir", type=click.Path(exists=True, file_okay=False))
@click.option("--boot", "n_boot", type=int, default=100, show_default=True, help="Bootstrap refits for the CIs.")
@click.option("--fix", "fix", multiple=True, help="Hold a constant, e.g. --fix C_OFFSET=0.1 (repeatable).")
@click.option("--objective", type=click.Choice(["agreement", "likelihood"]), default="agreement", show_default=True,
              help="agreement: fewest disagreeing runs (smoothed); likelihood: soft borders with fitted widths.")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--name", "out_name", default="fit_criteria.json", show_default=True,
              help="File written in SWEEP_DIR (keep several fits side by side).")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
def fit_criteria_cmd(sweep_dir, n_boot, fix, objective, seed, out_name, as_json):
    """Refit the criteria constants (2.22, 0.192, 1.35, 0.1) to a sweep, with 95 % bootstrap intervals.

    The default objective is the share of runs whose DEM regime the criteria get wrong (smoothed).

    Writes SWEEP/fit_criteria.json (or --name). The intervals come from local refits of bootstrap
    resamples: approximate.
    """
    from pathlib import Path

    from tqdm import tqdm

    from labkit._atomic import write_text
    from labkit.models.fitcriteria import fit_criteria
    from labkit.workflows.sweep import ResultStore

    if n_boot < 0:
        raise ParameterError(f"--boot must be >= 0, got {n_boot}.")
    fixed = {}
    for item in fix:
        name, _, val = item.partition("=")
        try:
            fixed[name.strip()] = float(val)
        except ValueError:
            raise ParameterError(f"--fix {item!r}: write NAME=VALUE, e.g. C_OFFSET=0.1.") from None
    df = ResultStore(sweep_dir).load()
    if df.empty:
        raise ParameterError(f"{sweep_dir}/results.parquet holds no runs; run labkit sweep -o {sweep_dir} first.")
    bar = tqdm(total=n_boot, desc="bootstrap", unit="fit", disable=None, file=sys.stderr)

    def prog(i):
        bar.update(i - bar.n)

    try:
        res = fit_criteria(df, n_boot=n_boot, seed=seed, fix=fixed, objective=objective, progress=prog)
    finally:
        bar.close()
    res["sweep"] = str(sweep_dir)
    res["labkit_version"] = __version__
    if "/" in out_name or not out_name.endswith(".json"):
        raise ParameterError(f"--name must be a file name ending in .json, got {out_name!r}.")
    write_text(Path(sweep_dir) / out_name, json.dumps(_json_clean(res), indent=2) + "\n")
    if as_json:
        click.echo(json.dumps(_json_clean(res), indent=2))
        return
    click.echo(f"{res['n_runs']} runs; agreement with the paper's constants {res['agreement_paper']:.1%}, "
               f"with the refitted ones {res['agreement_fitted']:.1%}")
    for n, e in res["constants"].items():
        tag = " (fixed)" if e.get("fixed") else f"  95 % CI [{e['ci95'][0]:.4g}, {e['ci95'][1]:.4g}]"
        click.echo(f"  {n:9s} {e['estimate']:.4g}{tag}   paper {e['paper']:g}")
    for n, e in res["widths"].items():
        ci = "fixed" if e.get("fixed") else f"95 % CI [{e['ci95'][0]:.3g}, {e['ci95'][1]:.3g}]"
        click.echo(f"  {n:9s} {e['estimate']:.3g}  {ci}  (border width, "
                   f"{'decades of Bi' if n == 'w_Bi' else 'decades of S'})")


COMMANDS = (predict, friction, precompression, report, demo, sweep, fit_criteria_cmd)
