"""Sweeps on Dask (labkit.workflows.sweep), the criteria refit (labkit.models.fitcriteria) and their CLI."""

import json
import math
import os
import signal
import threading
import time

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from labkit.cli import main
from labkit.errors import ParameterError
from labkit.models import criteria
from labkit.models.fitcriteria import PAPER, fit_criteria
from labkit.workflows.sweep import ResultStore, agreement, build_runs, parse_axis, run_key, run_sweep

SMALL = {"M": [37], "delta_wet": [0.22]}                               # 0.3-1 s per DEM run


def _runs(n_S=2, Bi=(0.3, 20.0), F_fr=(0.003,)):
    return build_runs({"S": list(np.linspace(1.2, 1.4, n_S)), "Bi": list(Bi), "F_fr": list(F_fr), **SMALL})


def _raw_rows(out):
    parts = sorted((out / "results.parquet").glob("part-*.parquet"))
    return pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True)


def test_axes_grid_and_samples():
    assert parse_axis("S", "1.2,1.4") == [1.2, 1.4]
    assert parse_axis("Bi", "0.3:20") == ("range", 0.3, 20.0)
    with pytest.raises(ParameterError, match="LO < HI"):
        parse_axis("Bi", "20:0.3")
    grid = build_runs({"S": [1.2, 1.4], "Bi": [0.3, 20.0], "delta_wet": [0.22], "F_fr": [0.003, 0.05]})
    assert len(grid) == 8 and len({run_key(r) for r in grid}) == 8
    # f given instead of F_fr: eqn:f inverted, f = sqrt(M) F_fr / H
    r = build_runs({"S": [1.3], "Bi": [3.0], "delta_wet": [0.22], "f": [0.5], "M": [61], "H": [2.0]})[0]
    assert math.sqrt(61) * r["F_fr"] / 2.0 == pytest.approx(0.5, rel=1e-12)
    # Latin hypercube over ranges: one point per stratum of each axis, Bi log-uniform
    lhs = build_runs({"S": ("range", 1.1, 1.6), "Bi": ("range", 0.1, 100.0), "delta_wet": [0.22]}, samples=20,
                     seed=3)
    S = np.array([r["S"] for r in lhs])
    lb = np.log10([r["Bi"] for r in lhs])
    assert np.all((S >= 1.1) & (S <= 1.6)) and np.all((lb >= -1) & (lb <= 2))
    assert sorted(np.floor((S - 1.1) / 0.5 * 20).astype(int)) == list(range(20))
    assert sorted(np.floor((lb + 1) / 3 * 20).astype(int)) == list(range(20))
    with pytest.raises(ParameterError, match="--samples"):
        build_runs({"S": ("range", 1.1, 1.6), "Bi": [1.0], "delta_wet": [0.22]})
    with pytest.raises(ParameterError, match="not both"):
        build_runs({"S": [1.2], "Bi": [1.0], "delta_wet": [0.22], "f": [0.1], "F_fr": [0.01]})
    with pytest.raises(ParameterError):
        build_runs({"S": [0.9], "Bi": [1.0], "delta_wet": [0.22]})       # S must exceed 1


def test_run_key_depends_on_every_input():
    r = _runs()[0]
    assert run_key(r) == run_key(dict(reversed(list(r.items()))))
    for k in ("S", "Bi", "F_fr", "seed"):
        assert run_key({**r, k: r[k] + 1}) != run_key(r)


def test_failing_run_is_recorded_and_the_sweep_goes_on(tmp_path):
    runs = _runs()
    runs[1] = {**runs[1], "transport": "bogus"}                      # simulate() raises ParameterError
    df = run_sweep(runs, tmp_path, workers=1, progress=False)
    assert len(df) == len(runs)
    bad = df[df.key == run_key(runs[1])].iloc[0]
    assert bad.status == "failed" and "transport" in bad.error
    assert (df.status == "ok").sum() == len(runs) - 1
    assert df[df.status == "ok"].regime.isin(["NC", "RC", "IC"]).all()


def test_interrupted_sweep_resumes_without_redoing_runs(tmp_path):
    runs = _runs(n_S=3)
    first = run_sweep(runs[:2], tmp_path, workers=1, progress=False)   # as if stopped after two runs
    t_first = dict(zip(first.key, first.finished_at, strict=True))
    df = run_sweep(runs, tmp_path, workers=1, progress=False)
    assert len(df) == len(runs) and df.key.is_unique
    for k, t in t_first.items():                                     # not run again
        assert df.set_index("key").loc[k, "finished_at"] == t
    assert len(_raw_rows(tmp_path)) == len(runs)                     # stored once each
    assert len(list((tmp_path / "results.parquet").glob("part-*.parquet"))) == 1   # compacted at the end
    again = run_sweep(runs, tmp_path, workers=1, progress=False)     # nothing left to do
    assert len(_raw_rows(tmp_path)) == len(runs) and len(again) == len(runs)


def test_sweep_survives_a_killed_worker(tmp_path):
    # a local cluster of 2 workers; one worker process is killed (SIGKILL) while runs are in flight.
    # Dask reschedules its tasks; every run must end present exactly once.
    from distributed import Client, LocalCluster

    runs = _runs(n_S=5, Bi=(0.3, 3.0, 20.0))                          # 15 runs of 0.3-1 s
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        client.run(lambda: __import__("labkit.models.dem.simulate"))  # warm imports and numba caches
        pids = list(client.run(os.getpid).values())
        killed = []

        addr = {v: k for k, v in client.run(os.getpid).items()}[pids[0]]

        def killer():  # kill the first worker while it is running a sweep task
            t_end = time.time() + 60
            while time.time() < t_end:
                busy = client.processing(workers=[addr]).get(addr, ())
                if any(str(k).startswith("labkit-run-") for k in busy):
                    time.sleep(0.2)
                    os.kill(pids[0], signal.SIGKILL)
                    killed.append(pids[0])
                    return
                time.sleep(0.05)

        th = threading.Thread(target=killer)
        th.start()
        df = run_sweep(runs, tmp_path, client=client, progress=False, flush_every=1)
        th.join()
    assert killed
    raw = _raw_rows(tmp_path)
    assert len(raw) == len(runs) and raw.key.is_unique
    assert set(raw.key) == {run_key(r) for r in runs}
    assert len(df) == len(runs)
    assert (df.status == "ok").sum() >= len(runs) - 1                 # at most the run that died is failed


def test_agreement_counts_and_near_border_exclusion():
    d = criteria.bi_rc(1.3, 0.22)
    df = pd.DataFrame({"S": [1.3, 1.3, 1.3], "Bi": [d * 1.2, d * 10, d / 10], "delta_wet": 0.22, "f": 0.04,
                       "status": "ok", "regime": ["NC", "RC", "RC"]})
    df["predicted"] = [str(criteria.predict_regime(s, b, 0.22, 0.04)) for s, b in zip(df.S, df.Bi, strict=True)]
    a = agreement(df)
    # run 0 lies a factor 1.2 above Bi_RC (within 0.2 decades): near; runs 1 (RC, agrees) and 2 (differs) far
    assert a["n"] == 3 and a["agree"] == pytest.approx(1 / 3)
    assert a["n_far"] == 2 and a["agree_far"] == pytest.approx(0.5)


def test_fit_recovers_known_constants():
    # synthetic "DEM" regimes from the criteria with altered constants (known truth) on 600 random
    # points; the refit must find them. Tolerance 15 %: the borders are only seen where points fall.
    rng = np.random.default_rng(0)
    n = 600
    S = rng.uniform(1.15, 1.7, n)
    Bi = 10 ** rng.uniform(-1.5, 2.5, n)
    f = rng.choice([0.04, 0.3, 0.7], n)
    truth = {"C_RC": 3.0, "C_IC": 0.25, "C_SIC": 1.25, "C_OFFSET": 0.1}
    code, _ = criteria.regime_codes(S, Bi, 0.22, f, constants=truth)
    df = pd.DataFrame({"S": S, "Bi": Bi, "delta_wet": 0.22, "f": f, "status": "ok",
                       "regime": np.asarray(criteria.REGIMES)[code]})
    for objective in ("agreement", "likelihood"):
        res = fit_criteria(df, n_boot=0, fix={"C_OFFSET": 0.1}, objective=objective)
        for k in ("C_RC", "C_IC", "C_SIC"):
            assert res["constants"][k]["estimate"] == pytest.approx(truth[k], rel=0.15), (objective, k)
        assert res["agreement_fitted"] > 0.97
        assert res["agreement_fitted"] > res["agreement_paper"]
        assert res["constants"]["C_RC"]["paper"] == PAPER["C_RC"]


def test_fit_bootstrap_intervals_cover_the_estimate():
    rng = np.random.default_rng(1)
    n = 200
    S = rng.uniform(1.15, 1.7, n)
    Bi = 10 ** rng.uniform(-1.5, 2.5, n)
    f = rng.choice([0.04, 0.7], n)
    code, _ = criteria.regime_codes(S, Bi, 0.22, f)
    df = pd.DataFrame({"S": S, "Bi": Bi, "delta_wet": 0.22, "f": f, "status": "ok",
                       "regime": np.asarray(criteria.REGIMES)[code]})
    res = fit_criteria(df, n_boot=8, fix={"C_OFFSET": 0.1})
    for k in ("C_RC", "C_IC", "C_SIC"):
        e = res["constants"][k]
        assert e["ci95"][0] <= e["estimate"] <= e["ci95"][1]
        assert e["ci95"][0] < PAPER[k] * 1.2 and e["ci95"][1] > PAPER[k] / 1.2   # truth is the paper's


def test_sweep_and_fit_cli(tmp_path):
    out = tmp_path / "SW"
    r = CliRunner().invoke(main, ["sweep", "--S", "1.2,1.4", "--Bi", "0.3,20", "--delta-wet", "0.22", "--M", "37",
                                  "--F-fr", "0.003", "--workers", "1", "-o", str(out)])
    assert r.exit_code == 0, r.output
    df = pd.read_parquet(out / "results.parquet")
    assert {"S", "Bi", "delta_wet", "f", "F_fr", "M", "regime", "status", "error", "wall_s"} <= set(df.columns)
    assert len(df) == 4 and (df.status == "ok").all()
    ag = json.loads((out / "agreement.json").read_text())
    assert ag["n_runs"] == 4 and sum(ag["regimes"].values()) == 4
    assert (out / "state_diagram.png").stat().st_size > 10_000
    bad = CliRunner().invoke(main, ["sweep", "--S", "1.2", "--Bi", "1", "--delta-wet", "0.22", "--f", "0.1",
                                    "--F-fr", "0.01", "-o", str(tmp_path / "X")])
    assert bad.exit_code == 2 and "not both" in bad.output
    few = CliRunner().invoke(main, ["fit-criteria", str(out), "--boot", "0"])
    assert few.exit_code == 2 and "at least 10" in few.output


def test_store_ignores_half_written_parts(tmp_path):
    store = ResultStore(tmp_path)
    store.append([{"key": "a", "S": 1.2, "status": "ok", "finished_at": 1.0}])
    (store.path / ".part-tmp.parquet").write_bytes(b"PAR1 truncated")  # a temporary left by a crash
    df = pd.read_parquet(store.path)                                   # readers skip hidden files
    assert list(df.key) == ["a"] and list(store.load().key) == ["a"]


def test_bad_sweep_command_keeps_the_earlier_spec(tmp_path):
    out = tmp_path / "SW"
    ok = CliRunner().invoke(main, ["sweep", "--S", "1.2", "--Bi", "0.3", "--delta-wet", "0.22", "--M", "37",
                                   "--workers", "1", "-o", str(out)])
    assert ok.exit_code == 0, ok.output
    before = (out / "sweep.json").read_text()
    bad = CliRunner().invoke(main, ["sweep", "--S", "1.2,1.2", "--Bi", "0.3", "--delta-wet", "0.22", "-o", str(out)])
    assert bad.exit_code == 2 and "twice" in bad.output
    assert (out / "sweep.json").read_text() == before


def test_a_second_sweep_into_the_same_folder_is_refused(tmp_path):
    from labkit.workflows.sweep import _lock

    held = _lock(tmp_path)                                           # as if another sweep were running
    try:
        with pytest.raises(ParameterError, match="another labkit sweep"):
            run_sweep(_runs()[:1], tmp_path, workers=1, progress=False)
    finally:
        held.close()
    assert len(run_sweep(_runs()[:1], tmp_path, workers=1, progress=False)) == 1   # free again


def _key_before_the_relaxation_option(run):
    # run_key as sweeps stored their runs before the option (labkit up to issue 16): the sha256 of the
    # sorted JSON of every input, floats by repr; written out here so a change of the formula fails
    import hashlib

    canon = json.dumps({k: (repr(float(v)) if isinstance(v, float) else v) for k, v in sorted(run.items())},
                       sort_keys=True)
    return hashlib.sha256(canon.encode()).hexdigest()[:16]


def test_a_fire_run_keeps_its_stored_key_and_a_fast_run_gets_another():
    fire = _runs()[0]
    assert fire["relaxation"] == "fire"                              # the default
    old = {k: v for k, v in fire.items() if k != "relaxation"}
    assert run_key(fire) == run_key(old) == _key_before_the_relaxation_option(old)
    fast = build_runs({"S": [fire["S"]], "Bi": [fire["Bi"]], "F_fr": [fire["F_fr"]], **SMALL},
                      options={"relaxation": "fast"})[0]
    assert fast == {**fire, "relaxation": "fast"}
    assert run_key(fast) != run_key(fire)
    with pytest.raises(ParameterError, match=r"relaxation \(--relaxation\) must be one of 'fire', 'fast', got 'x'"):
        build_runs({"S": [1.2], "Bi": [1.0], "delta_wet": [0.22]}, options={"relaxation": "x"})


def test_a_sweep_stored_before_the_relaxation_option_resumes_without_running(tmp_path):
    runs = _runs()
    # rows as an earlier labkit stored them: keys of the old formula, no relaxation column
    old_rows = [{"key": _key_before_the_relaxation_option({k: v for k, v in r.items() if k != "relaxation"}),
                 **{k: v for k, v in r.items() if k != "relaxation"}, "regime": "NC", "status": "ok",
                 "finished_at": 1.0 + i} for i, r in enumerate(runs)]
    ResultStore(tmp_path).append(old_rows)
    df = run_sweep(runs, tmp_path, workers=1, progress=False)       # all stored: no run, no cluster
    assert sorted(df.finished_at) == [1.0 + i for i in range(len(runs))]
    assert (df.relaxation == "fire").all()                           # FIRE was the only solver then


def test_run_one_passes_the_relaxation_to_simulate(monkeypatch):
    import labkit.models.dem.simulate as dem

    run = build_runs({"S": [1.4], "Bi": [20.0], "F_fr": [0.003], **SMALL}, options={"relaxation": "fast"})[0]
    seen = []
    original = dem.simulate

    def spy(*args, **kw):
        seen.append(kw.get("relaxation"))
        return original(*args, **kw)

    monkeypatch.setattr(dem, "simulate", spy)
    from labkit.workflows.sweep import run_one

    row = run_one(run)
    assert row["status"] == "ok", row["error"]
    assert seen == ["fast"] and row["relaxation"] == "fast" and row["key"] == run_key(run)
    # the run's end time is the fast solver's (FIRE ends at 9.13 here, fast at 11.05: they differ)
    monkeypatch.setattr(dem, "simulate", original)
    kw = dict(M=37, F_fr=0.003, n_frames=2)
    assert row["tau_end"] == original(1.4, 20.0, 0.22, relaxation="fast", **kw).tau_end
    assert row["tau_end"] != original(1.4, 20.0, 0.22, relaxation="fire", **kw).tau_end


def test_sweep_cli_relaxation(tmp_path):
    out = tmp_path / "SW"
    r = CliRunner().invoke(main, ["sweep", "--S", "1.4", "--Bi", "20", "--delta-wet", "0.22", "--M", "37",
                                  "--F-fr", "0.003", "--relaxation", "fast", "--workers", "1", "-o", str(out)])
    assert r.exit_code == 0, r.output
    df = pd.read_parquet(out / "results.parquet")
    assert list(df.relaxation) == ["fast"] and list(df.status) == ["ok"]
    assert json.loads((out / "sweep.json").read_text())["relaxation"] == "fast"
    bad = CliRunner().invoke(main, ["sweep", "--S", "1.4", "--Bi", "20", "--delta-wet", "0.22",
                                    "--relaxation", "slow", "-o", str(tmp_path / "X")])
    assert bad.exit_code == 2 and "'fire', 'fast'" in bad.output and not (tmp_path / "X").exists()


def test_the_committed_fig4_sweep_keeps_its_keys():
    # docs/data/fig4_sweep was stored before the relaxation option: its command, rebuilt from its
    # sweep.json, must give exactly its 231 stored keys (so it resumes with nothing to run)
    from pathlib import Path

    folder = Path(__file__).resolve().parents[2] / "docs" / "data" / "fig4_sweep"
    spec = json.loads((folder / "sweep.json").read_text())
    assert "relaxation" not in spec                                  # written by the older labkit
    runs = build_runs(spec["axes"], samples=spec["samples"], seed=spec["seed"], sampling=spec["sampling"],
                      options={k: spec[k] for k in ("polydispersity", "seed", "transport")})
    stored = ResultStore(folder).load()
    assert len(stored) == 231 and {run_key(r) for r in runs} == set(stored.key)
    assert (stored.relaxation == "fire").all()
