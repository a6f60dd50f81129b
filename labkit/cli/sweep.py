"""``labkit sweep`` and ``labkit fit-criteria``: DEM sweeps on Dask and refits of the criteria."""

from __future__ import annotations

import click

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
@click.option("--relaxation", type=click.Choice(["fire", "fast"]), default="fire", show_default=True,
              help="Quasi-static solver (docs/physics.md 24): fast gave FIRE's regime on 227 of 231 Fig. 4 runs, "
                   "5 times faster (docs/validation.md, issue 16).")
@click.option("--samples", type=click.IntRange(1, 1_000_000), default=None, help="Number of points over the ranges.")
@click.option("--sampling", type=click.Choice(["lhs", "random"]), default="lhs", show_default=True,
              help="Latin hypercube or uniform random sampling of the ranges.")
@click.option("--workers", type=click.IntRange(1, 256), default=2, show_default=True,
              help="Processes of the embedded Dask cluster.")
@click.option("--scheduler", default=None, help="Address of an existing Dask scheduler (tcp://host:8786) instead.")
@click.option("--retry-failed", is_flag=True, help="Run again the runs stored as failed.")
@click.option("-o", "--out", "out", type=click.Path(file_okay=False), required=True, help="Output folder SWEEP/.")
def sweep(S, Bi, delta_wet, f, F_fr, M, H, polydispersity, seed, transport, relaxation, samples, sampling, workers,
          scheduler, retry_failed, out):
    """Run a DEM parameter sweep on Dask; resumable (finished runs are skipped).

    Writes SWEEP/results.parquet (one row per run), SWEEP/sweep.json (the command's inputs),
    SWEEP/agreement.json and SWEEP/state_diagram.png.
    """
    import sys

    from labkit._atomic import check_writable
    from labkit.cli._options import agg
    from labkit.workflows.sweep import sweep as run

    check_writable(out)                                              # a read-only place: refused before any run
    agg()
    r = run(out, S=S, Bi=Bi, delta_wet=delta_wet, f=f, F_fr=F_fr, M=M, H=H, polydispersity=polydispersity,
            seed=seed, transport=transport, relaxation=relaxation, samples=samples, sampling=sampling,
            workers=workers, scheduler=scheduler, retry_failed=retry_failed, command=" ".join(sys.argv))
    ag = r.agreement
    far = "n/a" if ag["agree_far"] is None else f"{ag['agree_far']:.0%} of {ag['n_far']}"
    allr = "n/a" if ag["agree"] is None else f"{ag['agree']:.0%} of {ag['n']}"
    click.echo(f"{ag['n_runs']} runs ({ag['n_failed']} failed): DEM regime = predict_regime for {allr} runs, "
               f"{far} away from the borders; outputs in {out}/")
    if ag.get("n_rule_conflicts"):
        click.echo(f"  the closure and the paper's classification rules differ on {ag['n_rule_conflicts']} runs "
                   f"(the paper's rule agrees with predict_regime for {ag['agree_paper_rule']:.0%})")
    if ag["n_runs"] and ag["n_failed"] == ag["n_runs"]:
        from labkit.errors import LabkitError

        raise LabkitError(f"every run of the sweep failed; see the error column of {out}/results.parquet.")


@click.command("fit-criteria")
@click.argument("sweep_dir", type=click.Path(exists=True, file_okay=False))
@click.option("--boot", "n_boot", type=click.IntRange(0, 100_000), default=100, show_default=True,
              help="Bootstrap refits for the CIs.")
@click.option("--fix", "fix", multiple=True, help="Hold a constant, e.g. --fix C_OFFSET=0.1 (repeatable).")
@click.option("--objective", type=click.Choice(["agreement", "likelihood"]), default="agreement", show_default=True,
              help="agreement: fewest disagreeing runs (smoothed); likelihood: soft borders with fitted widths.")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--name", "out_name", default="fit_criteria.json", show_default=True,
              help="File written in SWEEP_DIR (keep several fits side by side).")
@click.option("--regime-column", type=click.Choice(["regime", "regime_closure", "regime_paper"]), default="regime",
              show_default=True, help="The DEM regime fitted: the run's (closure rule), or either rule's.")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
def fit_criteria(sweep_dir, n_boot, fix, objective, seed, out_name, regime_column, as_json):
    """Refit the criteria constants (2.22, 0.192, 1.35, 0.1) to a sweep, with 95 % bootstrap intervals.

    The default objective is the share of runs whose DEM regime the criteria get wrong (smoothed).

    Writes SWEEP/fit_criteria.json (or --name). The intervals come from local refits of bootstrap
    resamples: approximate.
    """
    import json

    from labkit.cli._options import progress_bar
    from labkit.errors import ParameterError
    from labkit.workflows.sweep import refit_criteria

    fixed = {}
    for item in fix:
        name, _, val = item.partition("=")
        try:
            fixed[name.strip()] = float(val)
        except ValueError:
            raise ParameterError(f"--fix {item!r}: write NAME=VALUE, e.g. C_OFFSET=0.1.") from None
    bar = progress_bar(n_boot, "bootstrap", "fit")
    try:
        res = refit_criteria(sweep_dir, n_boot=n_boot, fix=fixed, objective=objective, seed=seed, name=out_name,
                             regime_column=regime_column, progress=lambda i: bar.update(i - bar.n))
    finally:
        bar.close()
    if as_json:
        click.echo(json.dumps(res, indent=2))
        return
    click.echo(f"{res['n_runs']} runs; agreement with the paper's constants {res['agreement_paper']:.1%}, "
               f"with the refitted ones {res['agreement_fitted']:.1%}")
    for n, e in res["constants"].items():
        tag = " (fixed)" if e.get("fixed") else _ci(e.get("ci95"), ".4g")
        click.echo(f"  {n:9s} {e['estimate']:.4g}{tag}   paper {e['paper']:g}")
    for n, e in res["widths"].items():
        ci = "fixed" if e.get("fixed") else _ci(e.get("ci95"), ".3g")
        click.echo(f"  {n:9s} {e['estimate']:.3g}  {ci}  (border width, "
                   f"{'decades of Bi' if n == 'w_Bi' else 'decades of S'})")


def _ci(ci, fmt):
    if not ci or ci[0] is None or ci[1] is None:
        return "  (no interval: --boot 0)"
    return f"  95 % CI [{ci[0]:{fmt}}, {ci[1]:{fmt}}]"
