"""Tests of the regime rules (issue 16 item 1): closure of the final state, and the paper's rule."""

import numpy as np
import pytest

from labkit.errors import ParameterError
from labkit.models.dem.classify import classify_closure, classify_paper, final_clusters
from labkit.models.dem.packing import hexagonal_disk_count
from labkit.models.dem.simulate import simulate

DW = 0.22
TOL = 0.01 * DW        # the event-detection tolerance simulate() uses as contact tolerance


# ------------------------------------------------------------ hand-built states

def _hex(M=37):
    p = hexagonal_disk_count(M, delta_wet=DW)
    return p.positions.copy(), np.ones(p.M), p.bonds


def test_intact_packing_is_nc():
    pos, R, bonds = _hex()
    regime, info = classify_closure(pos, R, bonds, np.ones(len(bonds), bool), contact_tol=TOL)
    assert regime == "NC"
    assert info["n_clusters"] == 1 and info["n_broken"] == 0 and np.isnan(info["max_broken_gap"])


def test_broken_bonds_in_contact_are_rc():
    # bonds broken but the beads still overlap (the lattice spacing is 2 - delta_wet): one
    # cluster, nothing open
    pos, R, bonds = _hex()
    intact = np.ones(len(bonds), bool)
    intact[::3] = False
    regime, info = classify_closure(pos, R, bonds, intact, contact_tol=TOL)
    assert regime == "RC"
    assert info["n_open_broken"] == 0 and info["largest_cluster_fraction"] == 1.0
    assert info["max_broken_gap"] == pytest.approx(-DW)          # overlap of the wet lattice


def test_a_detached_half_is_ic_with_two_clusters():
    # cut every bond across x = 0 and move the right half by 0.64 radii: the bonds across the cut
    # are at 60 degrees to x, so they open by about half the shift less the overlap delta_wet:
    # two clusters, every cut bond open
    pos, R, bonds = _hex()
    right = pos[:, 0] > 1e-9
    cut = right[bonds[:, 0]] != right[bonds[:, 1]]
    pos[right, 0] += 0.64
    regime, info = classify_closure(pos, R, bonds, ~cut, contact_tol=TOL)
    assert regime == "IC"
    assert info["n_clusters"] == 2
    assert info["open_broken_fraction"] == 1.0
    assert info["max_broken_gap"] > 0.1
    n, labels = final_clusters(pos, R, bonds, ~cut, contact_tol=TOL)
    assert n == 2 and len(set(labels[right])) == 1 and len(set(labels[~right])) == 1


def test_an_open_pair_inside_one_cluster_is_ic():
    # one broken bond whose beads are held apart (a gap of 0.05) while every bead stays connected
    pos = np.array([[0.0, 0.0], [2.05, 0.0], [1.025, 1.7]])
    bonds = np.array([[0, 1], [1, 2], [0, 2]])
    regime, info = classify_closure(pos, np.ones(3), bonds, [False, True, True], contact_tol=TOL)
    assert regime == "IC"
    assert info["n_clusters"] == 1 and info["n_open_broken"] == 1


def test_a_gap_within_the_tolerance_counts_as_closed():
    pos = np.array([[0.0, 0.0], [2.0 + 0.5 * TOL, 0.0]])
    assert classify_closure(pos, np.ones(2), [[0, 1]], [False], contact_tol=TOL)[0] == "RC"
    pos[1, 0] = 2.0 + 2.0 * TOL
    assert classify_closure(pos, np.ones(2), [[0, 1]], [False], contact_tol=TOL)[0] == "IC"


def test_bad_inputs_raise():
    with pytest.raises(ParameterError, match="contact_tol"):
        classify_closure(np.zeros((2, 2)), np.ones(2), [[0, 1]], [True], contact_tol=-1.0)
    with pytest.raises(ParameterError, match="intact"):
        classify_closure(np.zeros((2, 2)), np.ones(2), [[0, 1]], [True, False], contact_tol=TOL)
    with pytest.raises(ParameterError, match="classification"):
        simulate(1.4, 1.0, DW, M=7, classification="energy")


def test_paper_rule_counts_breaks_after_the_energy_peak():
    # 4 breaks at the burst after the peak (tau = 1), 13 later: 13 > 3 * 4 -> IC; 12 -> RC
    pos = np.array([[0.0, 0.0], [1.8, 0.0]])
    bonds = np.array([[0, 1]])
    energy_tau, energy = [0.0, 1.0, 2.0], [0.0, 5.0, 1.0]
    assert classify_paper(100, [1.5] * 4 + [3.0] * 13, energy_tau, energy, pos, bonds)[0] == "IC"
    regime, info = classify_paper(100, [1.5] * 4 + [3.0] * 12, energy_tau, energy, pos, bonds)
    assert regime == "RC" and info["broken_at_max_energy"] == 4 and info["broken_after_max_energy"] == 12


# ---------------------------------------------- the Fig. 4 runs quoted in issue 16

def test_closed_packing_quoted_in_the_issue_is_rc_not_ic():
    # issue 16: S = 1.5, Bi = 30, delta_wet = 0.22, M = 187, F_fr = 0.003 breaks 102 bonds, ends
    # with every broken pair in contact (largest gap 0.0004 R_wet) and was labelled IC by the paper's
    # rule: by closure it is RC; the paper's label is still reported beside it
    r = simulate(1.5, 30.0, DW, M=187, F_fr=0.003, n_frames=2)
    s = r.summary()
    assert r.regime == "RC" and s["regime_closure"] == "RC"
    assert s["regime_paper"] == "IC"
    assert s["class_n_clusters"] == 1 and s["class_open_broken_fraction"] == 0.0
    assert r.n_broken > 0
    assert s["class_max_broken_gap"] < s["class_contact_tol"]


def test_classification_selects_the_reported_regime():
    a = simulate(1.4, 20.0, DW, M=37, F_fr=0.003, n_frames=2, classification="paper")
    b = simulate(1.4, 20.0, DW, M=37, F_fr=0.003, n_frames=2)
    assert a.regime == a.regime_paper and b.regime == b.regime_closure
    assert (a.regime_paper, a.regime_closure) == (b.regime_paper, b.regime_closure)
    assert a.summary()["classification"] == "paper" and b.summary()["classification"] == "closure"


@pytest.mark.parametrize("S, Bi, F_fr", [
    (1.25, 0.1, 0.05),   # f = 0.684: open clusters, bond-distance CV 0.07 (issue 16)
    (1.45, 3.0, 0.02),   # f = 0.273: open clusters, CV 0.08
    (1.2, 10.0, 0.05),   # f = 0.684: labelled RC by the paper's rule, most broken pairs open
])
def test_open_packings_quoted_in_the_issue_are_not_rc(S, Bi, F_fr):
    r = simulate(S, Bi, DW, M=187, F_fr=F_fr, n_frames=2)
    s = r.summary()
    assert r.regime == "IC"
    assert s["class_open_broken_fraction"] > 0.5
    assert s["class_max_broken_gap"] > 5 * s["class_contact_tol"]   # clearly open, not a tolerance call


def test_fit_criteria_names_a_missing_regime_column():
    import pandas as pd

    from labkit.models.fitcriteria import fit_criteria

    df = pd.DataFrame({"S": [1.4], "Bi": [1.0], "delta_wet": [DW], "f": [0.04], "regime": ["RC"], "status": ["ok"]})
    with pytest.raises(ParameterError, match="regime_column 'regime_paper'"):
        fit_criteria(df, regime_column="regime_paper")
