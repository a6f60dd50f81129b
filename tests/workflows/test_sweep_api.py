"""labkit.sweep and labkit.workflows.sweep.refit_criteria as a notebook calls them."""

from __future__ import annotations

import json

import pytest

import labkit
from labkit.errors import ParameterError
from labkit.workflows.sweep import refit_criteria


def test_sweep_returns_runs_and_agreement_and_records_the_command(tmp_path):
    r = labkit.sweep(tmp_path, S=[1.4], Bi=[0.3, 20.0], delta_wet=[0.22], F_fr=[0.003], M=[7], workers=1,
                     progress=False, command="test")
    assert sorted(r.results.Bi) == [0.3, 20.0] and set(r.results.status) == {"ok"}
    assert r.agreement["n_runs"] == 2
    assert json.loads((tmp_path / "sweep.json").read_text())["command"] == "test"


@pytest.mark.parametrize("name", ["sweep.json", "agreement.json", "results.parquet", "../x.json", "fit.txt"])
def test_a_refit_cannot_replace_the_sweeps_own_files(tmp_path, name):
    with pytest.raises(ParameterError, match="name"):
        refit_criteria(tmp_path, name=name)


def test_a_sweep_too_large_to_finish_is_refused_before_anything_is_written(tmp_path):
    with pytest.raises(ParameterError, match="more than"):
        labkit.sweep(tmp_path / "big", S=(1.1, 1.6), Bi=(0.1, 100.0), delta_wet=[0.22], F_fr=[0.003],
                     samples=None, M=list(range(7, 2007)), H=list(range(1, 1001)), progress=False)
    assert not (tmp_path / "big").exists()


def test_a_bad_relaxation_is_refused_before_anything_is_written(tmp_path):
    with pytest.raises(ParameterError, match=r"relaxation.*'fire', 'fast'.*'slow'"):
        labkit.sweep(tmp_path / "sw", S=[1.4], Bi=[0.3], delta_wet=[0.22], F_fr=[0.003], M=[7],
                     relaxation="slow", progress=False)
    assert not (tmp_path / "sw").exists()
