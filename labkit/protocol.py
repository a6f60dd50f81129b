"""Experiment protocols: YAML files validated with pydantic, resolved against measurements.

A protocol names the material (a preset, optionally with overrides), the
geometry, the drying condition (a mass-transfer coefficient, a Biot number, or an
air flow with its calibration), the substrate friction, the imaging calibration
and the analysis settings; see ``protocols/``. Units are in the key names. A
measured value may carry its spread, ``{value: 8.6e-7, std: 6.2e-7}``; a plain
number is exact. An unknown key, or a key without its unit, is an error naming
the key. Ranges are the ones of :mod:`labkit.params.validation`.

Measured inputs feed the prediction through two markers:

* ``from_analysis`` (the ``summary.json`` of ``labkit analyze``):
  ``geometry.packing_radius_um`` (``packing_radius_wet_um``), ``drying.Bi``
  (the designated ``biot.Bi`` with its ``biot.ci95``) and ``imaging.t_wet_s``
  (the time of the wet state, ``t_wet_s``). Without a ``drying`` section the
  Biot number comes from the analysis.
* ``from_beads`` (the ``summary.json`` of ``labkit beads``): ``material.S``,
  ``material.R_wet_um`` and ``material.D_wet_cm2_s`` (``{mean, std}`` over
  ``n_good`` fits).

:meth:`Protocol.resolve` combines a protocol with the measurements (and values
given on the command line) into a :class:`ResolvedProtocol`: the value and
standard deviation of every input of the state variables, each with its
provenance (docs/physics.md section 18 says which uncertainty a measurement
carries).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from labkit._docs import fill_doc
from labkit._validate import checked
from labkit.errors import InputFileError, LabkitError, ParameterError
from labkit.params import (
    GAMMA_WATER_N_M,
    Material,
    StateVariables,
    check_Bi,
    check_M,
    check_packing_radius_um,
    check_std,
    friction_parameter,
    get_material,
    monolayer_bead_count,
    state_variables,
    validation,
)
from labkit.params.validation import PARAM_DOC

__all__ = ["Protocol", "Measured", "ResolvedProtocol", "load_protocol", "read_summary", "beads_uncertainty",
           "OVERRIDABLE"]

FromAnalysis = Literal["from_analysis"]
FromBeads = Literal["from_beads"]

#: Inputs that :meth:`Protocol.resolve` accepts in ``overrides`` (values given on the command line).
OVERRIDABLE = ("R_wet_um", "S", "D_wet_cm2_s", "delta_wet", "F_fr_hat", "packing_radius_um", "monolayers", "M",
               "h_um_s", "Bi", "flow_ml_min", "t_wet_s")

_UNITS = {"R_wet_um": "um", "S": "", "D_wet_cm2_s": "cm^2/s", "delta_wet": "", "F_fr_hat": "",
          "packing_radius_um": "um", "monolayers": "", "M": "", "h_um_s": "um/s", "Bi": "", "flow_ml_min": "ml/min",
          "t_wet_s": "s", "f": "", "Bi_continuum": ""}
_MATERIAL_KEYS = ("R_wet_um", "S", "D_wet_cm2_s", "delta_wet", "F_fr_hat")
_BEADS_KEYS = ("R_wet_um", "S", "D_wet_cm2_s")
#: The range check of each checked key (labkit.params.validation.RANGES: one definition of each range).
_CHECKS = {k: getattr(validation, f"check_{k}") for k in validation.RANGES}
#: The entries of the arguments that the methods (and :func:`labkit.uncertainty.resolved`) share, written once;
#: ``protocol_doc`` fills the ``{params: ...}`` lines of their docstrings (see :mod:`labkit._docs`).
PROTOCOL_DOC = {
    **PARAM_DOC,
    "packing_radius_um": ("float, optional", "A wet packing radius (um) that replaces the protocol's (exact)."),
    "analysis+beads": ("dict, str or path-like, optional", "Summaries of ``labkit analyze`` and ``labkit beads`` "
                       "(their ``summary.json``, or its folder), as in :meth:`labkit.protocol.Protocol.resolve`."),
    "ResolvedProtocol": ("ResolvedProtocol", "The inputs with their uncertainties and provenance."),
}
protocol_doc = fill_doc(PROTOCOL_DOC)
_FLAG = {"analysis": "--analysis OUT (the -o folder of labkit analyze; Python: analysis=...)",
         "beads": "--beads BEADS (the -o folder of labkit beads; Python: beads=...)"}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Measured(_Strict):
    """A measured value with its standard deviation (same unit as the key it sits under).

    Examples
    --------
    >>> Measured(value=8.6e-7, std=6.2e-7).std
    6.2e-07
    """

    value: float
    std: float = 0.0

    @field_validator("std")
    @classmethod
    def _std(cls, v):
        check_std(v, "std")
        return v


Num = float | Measured
"""A plain number (exact) or ``{value: ..., std: ...}`` (a measurement with its 1-sigma spread)."""


def _val(x):
    return None if x is None else (x.value if isinstance(x, Measured) else float(x))


def _std(x):
    return x.std if isinstance(x, Measured) else 0.0


def _in_range(v, name):
    """Field validator body: check a number or the value of ``{value, std}`` with labkit's range check."""
    if v is not None and not isinstance(v, str):
        _CHECKS[name](_val(v), name=name)
    return v


class MaterialSpec(_Strict):
    """A preset and/or explicit values; explicit values override the preset with their own std (a plain
    number is exact). ``S``, ``R_wet_um`` and ``D_wet_cm2_s`` may be ``from_beads``."""

    preset: str | None = None
    R_wet_um: Num | FromBeads | None = None
    S: Num | FromBeads | None = None
    D_wet_cm2_s: Num | FromBeads | None = None
    delta_wet: Num | None = None
    F_fr_hat: Num | None = None
    gamma_n_m: float | None = None

    @field_validator("R_wet_um", "S", "D_wet_cm2_s", "delta_wet", "F_fr_hat", "gamma_n_m")
    @classmethod
    def _range(cls, v, info):
        return _in_range(v, info.field_name)

    @model_validator(mode="after")
    def _complete(self):
        if self.preset is not None:
            get_material(self.preset)
        else:
            missing = [k for k in _MATERIAL_KEYS if getattr(self, k) is None]
            if missing:
                raise ValueError(f"give a preset or all of {', '.join(_MATERIAL_KEYS)}; missing {missing}")
        return self

    def entries(self) -> dict:
        """``{key: (value, std, source, origin)}`` of the material, ``value`` the string ``from_beads`` there.

        Returns
        -------
        dict
            One entry per material key, and ``gamma_n_m``.

        Examples
        --------
        >>> MaterialSpec(preset="sephadex-g50f", S=1.4).entries()["S"]
        (1.4, 0.0, 'protocol', 'material.S')
        """
        base = get_material(self.preset) if self.preset is not None else None
        out = {}
        for k in (*_MATERIAL_KEYS, "gamma_n_m"):
            v = getattr(self, k)
            if v is None:
                out[k] = (getattr(base, k), getattr(base, f"{k}_std", 0.0), "preset", base.name) if base else \
                    (GAMMA_WATER_N_M, 0.0, "default", "water at about 21 C")  # only gamma_n_m can be missing
            elif isinstance(v, str):
                out[k] = (v, None, "measured", None)
            else:
                out[k] = (_val(v), _std(v), "protocol", f"material.{k}")
        return out

    def resolve(self) -> Material:
        """The :class:`labkit.params.Material` of the protocol's own values (no measurements).

        Returns
        -------
        Material
            The preset with the explicit values replacing its own.

        Raises
        ------
        ParameterError
            If a value is ``from_beads`` (use :meth:`Protocol.resolve` with ``beads=``).

        Examples
        --------
        >>> MaterialSpec(preset="sephadex-g50f", S=1.4).resolve().S
        1.4
        """
        ent = self.entries()
        fb = [k for k, e in ent.items() if isinstance(e[0], str)]
        if fb:
            raise ParameterError(f"material.{fb[0]} is from_beads: pass {_FLAG['beads']} or give a value.")
        return _material(self, ent)


def _material(spec: MaterialSpec, ent: dict) -> Material:
    kw = {k: ent[k][0] for k in (*_MATERIAL_KEYS, "gamma_n_m")}
    kw.update({f"{k}_std": ent[k][1] for k in _MATERIAL_KEYS})
    name = spec.preset or "custom"
    if any(e[2] == "measured" for e in ent.values()):
        name += " + beads"
    src = get_material(spec.preset).source if spec.preset else ""
    return Material(name=name, source=src, **kw)


class GeometrySpec(_Strict):
    """``packing_radius_um``: a value, ``{value, std}``, or ``from_analysis`` (the wet radius that
    ``labkit analyze`` measured); ``monolayers`` H (required for a prediction); ``M`` beads (default: from
    the radii)."""

    packing_radius_um: Num | FromAnalysis
    monolayers: float | None = None
    M: float | None = None

    @field_validator("packing_radius_um", "monolayers", "M")
    @classmethod
    def _range(cls, v, info):
        return _in_range(v, info.field_name)


class AirFlowCalibration(_Strict):
    """Measured mass-transfer coefficients at air flows of the test cell (interpolated log-log)."""

    flow_ml_min: list[float] = Field(min_length=2)
    h_um_s: list[float] = Field(min_length=2)

    @model_validator(mode="after")
    def _shape(self):
        if len(self.flow_ml_min) != len(self.h_um_s):
            raise ValueError("flow_ml_min and h_um_s must have the same length")
        if any(v <= 0 for v in self.flow_ml_min + self.h_um_s):
            raise ValueError("flows and h values must be > 0")
        if any(b <= a for a, b in zip(self.flow_ml_min, self.flow_ml_min[1:], strict=False)):
            raise ValueError("flow_ml_min must increase")
        return self

    def h_at(self, flow):
        """Mass-transfer coefficient at ``flow`` by log-log interpolation of the calibration.

        Parameters
        ----------
        flow : float or ndarray
            Air flow, ml/min, within the calibrated range.

        Returns
        -------
        ndarray
            ``h``, um/s.

        Raises
        ------
        ParameterError
            If a flow lies outside the calibration.

        Examples
        --------
        >>> cal = AirFlowCalibration(flow_ml_min=[100, 400], h_um_s=[0.5, 2.0])
        >>> round(float(cal.h_at(200.0)), 12)
        1.0
        """
        x = np.log(np.asarray(self.flow_ml_min))
        f = np.log(np.asarray(flow, dtype=float))
        bad = (f < x[0] - 1e-12) | (f > x[-1] + 1e-12)
        if np.any(bad):
            worst = float(np.exp(np.atleast_1d(f)[np.atleast_1d(bad)][0]))
            raise ParameterError(f"drying.air_flow.flow_ml_min {worst:g} lies outside the calibration "
                                 f"({self.flow_ml_min[0]:g}-{self.flow_ml_min[-1]:g} ml/min); extend the calibration.")
        return np.exp(np.interp(f, x, np.log(np.asarray(self.h_um_s))))


class AirFlowSpec(_Strict):
    flow_ml_min: Num
    calibration: AirFlowCalibration

    @field_validator("flow_ml_min")
    @classmethod
    def _range(cls, v, info):
        return _in_range(v, info.field_name)


class DryingSpec(_Strict):
    """Exactly one of ``h_um_s`` (mass-transfer coefficient), ``Bi`` (the paper's; or ``from_analysis``)
    or ``air_flow``."""

    h_um_s: Num | None = None
    Bi: Num | FromAnalysis | None = None
    air_flow: AirFlowSpec | None = None

    @field_validator("h_um_s", "Bi")
    @classmethod
    def _range(cls, v, info):
        return _in_range(v, info.field_name)

    @model_validator(mode="after")
    def _one(self):
        if sum(v is not None for v in (self.h_um_s, self.Bi, self.air_flow)) != 1:
            raise ValueError("give exactly one of h_um_s (mass-transfer coefficient, um/s), Bi and air_flow")
        return self

    def h_nominal(self):
        """The nominal mass-transfer coefficient (um/s), None when the protocol gives Bi.

        Returns
        -------
        float or None
            ``h_um_s``, or the calibration's ``h`` at the nominal air flow.

        Examples
        --------
        >>> DryingSpec(h_um_s=0.9).h_nominal()
        0.9
        """
        if self.air_flow is not None:
            return float(self.air_flow.calibration.h_at(_val(self.air_flow.flow_ml_min)))
        return _val(self.h_um_s)


class SubstrateSpec(_Strict):
    F_fr_hat: Num | None = None
    name: str | None = None

    @field_validator("F_fr_hat")
    @classmethod
    def _range(cls, v, info):
        return _in_range(v, info.field_name)


class ImagingSpec(_Strict):
    """Calibration of the time-lapse (overrides the file's metadata); ``t_wet_s`` the time of the wet
    state on the stack's clock (default: the first frame; ``from_analysis``)."""

    pixel_size_um: float | None = Field(None, gt=0)
    interval_s: float | None = Field(None, gt=0)
    channel: int | Literal["grey"] | None = None
    t_wet_s: float | FromAnalysis | None = None

    @field_validator("t_wet_s")
    @classmethod
    def _finite(cls, v):
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError(f"must be finite, got {v}")
        return v


class AnalysisSpec(_Strict):
    """Settings of ``labkit analyze`` (its option names)."""

    polarity: Literal["auto", "bright", "dark"] = "auto"
    ring: float = Field(0.9, gt=0, lt=1)
    split: float = Field(0.9, gt=0, lt=1)
    close_px: int = Field(2, ge=0)
    min_crack_deg: float = Field(1.0, ge=0, lt=360)


class BeadsSpec(_Strict):
    """Settings of ``labkit beads``."""

    radius_range_um: tuple[float, float] | None = None
    edge: Literal["auto", "plateau", "rim"] = "auto"
    polarity: Literal["auto", "bright", "dark"] = "auto"
    pixel_size_um: float | None = Field(None, gt=0)
    interval_s: float | None = Field(None, gt=0)


class UncertaintySpec(_Strict):
    """Monte Carlo propagation of the measured spreads (``labkit predict``)."""

    samples: int = Field(2000, ge=100, le=1_000_000)
    seed: int = 0


class Protocol(_Strict):
    """A drying experiment: material, geometry, drying, substrate, imaging and analysis settings.

    ``drying`` may be left out when the Biot number comes from the analysis.

    Examples
    --------
    >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
    ...                              "geometry": {"packing_radius_um": 800, "monolayers": 1},
    ...                              "drying": {"Bi": 12}})
    >>> p.state().Bi
    12.0
    """

    name: str = ""
    description: str = ""
    material: MaterialSpec
    geometry: GeometrySpec
    drying: DryingSpec | None = None
    substrate: SubstrateSpec = SubstrateSpec()
    imaging: ImagingSpec = ImagingSpec()
    analysis: AnalysisSpec = AnalysisSpec()
    beads: BeadsSpec = BeadsSpec()
    uncertainty: UncertaintySpec = UncertaintySpec()

    def material_resolved(self, beads=None, analysis=None) -> Material:
        """The material, with the ``from_beads`` values taken from ``beads``.

        Parameters
        ----------
        beads : dict, str or path-like, optional
            A beads summary (the dict of ``summary.json``) or its folder or file.
        analysis : dict, str or path-like, optional
            An analysis summary: its packing radius sets the bead count ``M`` in
            the beads' uncertainty when the geometry is ``from_analysis``
            (without it, the sizing's term alone).

        Returns
        -------
        Material
            Nominal values and their standard deviations (docs/physics.md 18).

        Raises
        ------
        ParameterError
            If a value is ``from_beads`` and no ``beads`` is given, or the summary is malformed.

        Examples
        --------
        >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f", "S": "from_beads"},
        ...                              "geometry": {"packing_radius_um": 800}})
        >>> beads = {"S": {"mean": 1.33, "std": 0.07}, "R_wet_um": {"mean": 65.0, "std": 5.0}, "n_good": 12}
        >>> p.material_resolved(beads).S
        1.33
        """
        if beads is None:
            return self.material.resolve()
        return _resolve(self, analysis, beads, {}, partial=True)

    def packing_radius(self, measured_um: float | None = None) -> tuple[float, float]:
        """``(value, std)`` of the packing radius, um; ``measured_um`` replaces the protocol's.

        Parameters
        ----------
        measured_um : float, optional
            A measured wet packing radius, um (taken as exact).

        Returns
        -------
        tuple of float
            The value and its standard deviation.

        Raises
        ------
        ParameterError
            If the protocol says ``from_analysis`` and no measurement is given.

        Examples
        --------
        >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
        ...                              "geometry": {"packing_radius_um": {"value": 800, "std": 25}}})
        >>> p.packing_radius()
        (800.0, 25.0)
        """
        g = self.geometry.packing_radius_um
        if measured_um is not None:
            return float(check_packing_radius_um(measured_um)), 0.0
        if g == "from_analysis":
            raise ParameterError(f"geometry.packing_radius_um is from_analysis: pass {_FLAG['analysis']} "
                                 "or give a value in um.")
        return _val(g), _std(g)

    @protocol_doc
    def state(self, packing_radius_um: float | None = None, *, analysis=None, beads=None) -> StateVariables:
        """The state variables (S, Bi, delta_wet, f) at the nominal values: ``self.resolve(...).state()``.

        {params: packing_radius_um, analysis+beads}

        {returns: StateVariables}

        {raises: If :meth:`resolve` raises.}

        See Also
        --------
        ResolvedProtocol.state : the same, for the resolved inputs.

        {refs: eqn:bc, eqn:f}

        {examples}
        >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
        ...                              "geometry": {"packing_radius_um": 800, "monolayers": 1},
        ...                              "drying": {"h_um_s": 0.9}})
        >>> round(p.state().Bi, 1)
        30.7
        """
        return self.resolve(analysis=analysis, beads=beads, overrides=_radius_override(packing_radius_um)).state()

    @protocol_doc
    def uncertain_inputs(self, packing_radius_um: float | None = None, *, analysis=None, beads=None) -> dict:
        """Every input of the state variables as ``name: (value, std)`` (std 0 when exact).

        {params: packing_radius_um, analysis+beads}

        Returns
        -------
        dict
            ``{name: (value, std)}`` for ``R_wet_um``, ``S``, ``D_wet_cm2_s``,
            ``delta_wet``, ``F_fr_hat``, ``packing_radius_um`` and one of
            ``h_um_s``, ``Bi``, ``flow_ml_min``.

        Raises
        ------
        ParameterError
            As :meth:`resolve`.

        Examples
        --------
        >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
        ...                              "geometry": {"packing_radius_um": 800, "monolayers": 1},
        ...                              "drying": {"Bi": 12}})
        >>> p.uncertain_inputs()["S"]
        (1.3, 0.16)
        """
        return self.resolve(analysis=analysis, beads=beads,
                            overrides=_radius_override(packing_radius_um)).uncertain_inputs()

    @protocol_doc
    def resolve(self, *, analysis=None, beads=None, overrides: Mapping | None = None) -> ResolvedProtocol:
        """The protocol with its ``from_analysis`` / ``from_beads`` fields filled from the measurements.

        Every input of the state variables gets a value, a standard deviation and
        its provenance: ``measured`` (the summary file and the method),
        ``protocol`` (the key), ``preset`` (the material preset), ``override``
        (given by the caller, e.g. on the command line) or ``derived``. A field
        the protocol gives a number for keeps that number even when a
        measurement exists; a note then says what was measured.

        Parameters
        ----------
        analysis : dict, str or path-like, optional
            The summary of ``labkit analyze`` (the dict of ``summary.json``) or
            its folder or file: ``packing_radius_wet_um``, ``biot.Bi`` with
            ``biot.ci95``, ``t_wet_s``.
        beads : dict, str or path-like, optional
            The summary of ``labkit beads``: ``S``, ``R_wet_um``,
            ``D_wet_cm2_s`` as ``{mean, std}`` and ``n_good``.
        overrides : mapping, optional
            Values that replace the protocol's, ``name: value`` or
            ``name: (value, std)``, names in :data:`OVERRIDABLE`. ``Bi`` or
            ``h_um_s`` replaces the protocol's drying.

        {returns: ResolvedProtocol}

        Raises
        ------
        ParameterError
            If a ``from_analysis`` / ``from_beads`` field has no measurement (the
            message names the field and the flag to pass), if a summary is
            malformed, if ``geometry.monolayers`` is missing (its effect is in
            the message), or if a value is out of range.
        InputFileError
            If a summary file cannot be read.

        References
        ----------
        Cho et al. (2019), ``eqn:bc``, ``eqn:f``; docs/physics.md 18.

        Examples
        --------
        >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f", "S": "from_beads"},
        ...                              "geometry": {"packing_radius_um": 800, "monolayers": 1},
        ...                              "drying": {"Bi": 12}})
        >>> beads = {"S": {"mean": 1.33, "std": 0.07}, "n_good": 12}
        >>> r = p.resolve(beads=beads)
        >>> r.state().S, [row["source"] for row in r.provenance if row["variable"] == "S"]
        (1.33, ['measured'])
        """
        return _resolve(self, analysis, beads, dict(overrides or {}))


def _radius_override(packing_radius_um):
    return None if packing_radius_um is None else {"packing_radius_um": packing_radius_um}


@dataclass(frozen=True)
class ResolvedProtocol:
    """A protocol resolved against its measurements: every input with its uncertainty and provenance.

    Made by :meth:`Protocol.resolve`; :func:`labkit.uncertainty.predict_mc` and
    :func:`labkit.uncertainty.solve_for` take it as they take a protocol.

    Attributes
    ----------
    protocol : Protocol
        The protocol.
    material : Material
        The material with the measured values (nominal value and std).
    inputs : dict
        ``name: (value, std)`` of every input the Monte Carlo draws.
    packing_radius_um : float
        Wet packing radius, um.
    M : float or None
        The protocol's fixed bead count, or None (from the radii, per draw).
    H : float
        Number of monolayers.
    drying : str
        Which drying input there is: ``"h_um_s"``, ``"Bi"`` or ``"flow_ml_min"``.
    t_wet_s : float or None
        Time of the wet state on the stack's clock, s (None: the first frame).
    provenance : tuple of dict
        One row per input and state variable: ``variable``, ``value``, ``std``,
        ``unit``, ``source``, ``origin``, ``method``.
    notes : tuple of str
        What was measured but not used, what replaced what.

    Examples
    --------
    >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
    ...                              "geometry": {"packing_radius_um": 800, "monolayers": 1},
    ...                              "drying": {"Bi": 12}})
    >>> r = p.resolve()
    >>> r.inputs["Bi"], r.drying
    ((12.0, 0.0), 'Bi')
    """

    protocol: Protocol
    material: Material
    inputs: dict
    packing_radius_um: float
    M: float | None
    H: float
    drying: str
    t_wet_s: float | None = None
    provenance: tuple = ()
    notes: tuple = ()
    _rows: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def samples(self) -> int:
        """Monte Carlo draws of the protocol (``uncertainty.samples``)."""
        return self.protocol.uncertainty.samples

    @property
    def seed(self) -> int:
        """Seed of the Monte Carlo (``uncertainty.seed``)."""
        return self.protocol.uncertainty.seed

    @property
    def air_flow_calibration(self) -> AirFlowCalibration | None:
        """The air-flow calibration when the drying is an air flow, else None."""
        d = self.protocol.drying
        return d.air_flow.calibration if self.drying == "flow_ml_min" and d is not None and d.air_flow else None

    def uncertain_inputs(self) -> dict:
        """``name: (value, std)`` of every input the Monte Carlo draws (a copy).

        Returns
        -------
        dict
            As :meth:`Protocol.uncertain_inputs`.

        Examples
        --------
        >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
        ...                              "geometry": {"packing_radius_um": 800, "monolayers": 1},
        ...                              "drying": {"Bi": 12}})
        >>> sorted(p.resolve().uncertain_inputs())
        ['Bi', 'D_wet_cm2_s', 'F_fr_hat', 'R_wet_um', 'S', 'delta_wet', 'packing_radius_um']
        """
        return dict(self.inputs)

    @protocol_doc
    def state(self) -> StateVariables:
        """The state variables (S, Bi, delta_wet, f) at the nominal values.

        {returns: StateVariables}

        {raises: If a value is out of range.}

        {refs: eqn:bc, eqn:f; docs/physics.md 8, 10}

        {examples}
        >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
        ...                              "geometry": {"packing_radius_um": 856, "monolayers": 1, "M": 187},
        ...                              "drying": {"Bi": 20}, "substrate": {"F_fr_hat": 0.003}})
        >>> round(p.resolve().state().f, 4)
        0.041
        """
        x = {k: v for k, (v, _) in self.inputs.items()}
        h = None
        if self.drying == "h_um_s":
            h = x["h_um_s"]
        elif self.drying == "flow_ml_min":
            h = float(self.air_flow_calibration.h_at(x["flow_ml_min"]))
        mat = replace(self.material, **{k: x[k] for k in _MATERIAL_KEYS})
        return state_variables(mat, packing_radius_um=x["packing_radius_um"], h_um_s=h,
                               Bi=x["Bi"] if self.drying == "Bi" else None, F_fr_hat=x["F_fr_hat"],
                               monolayers=self.H, M=self.M)

    def regime_by_monolayers(self, H=(1, 2, 3, 4)) -> dict:
        """The nominal regime for other numbers of monolayers: ``f`` scales as ``1 / H`` (``eqn:f``).

        Parameters
        ----------
        H : sequence of float
            Numbers of monolayers (each >= 1).

        Returns
        -------
        dict
            ``{H: regime}``.

        Raises
        ------
        ParameterError
            If an ``H`` is below 1.

        References
        ----------
        Cho et al. (2019), ``eqn:f``, ``eqn:SIC``, ``eqn:BiIC``.

        Examples
        --------
        >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
        ...                              "geometry": {"packing_radius_um": 3000, "monolayers": 1},
        ...                              "drying": {"Bi": 30}})
        >>> p.resolve().regime_by_monolayers((1, 4))
        {1: 'IC', 4: 'RC'}
        """
        return _regimes_by_h(self.state(), H)

    def provenance_table(self):
        """The provenance as a table (one row per variable).

        Returns
        -------
        pandas.DataFrame
            Columns ``variable``, ``value``, ``std``, ``unit``, ``source``, ``origin``, ``method``.

        Examples
        --------
        >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
        ...                              "geometry": {"packing_radius_um": 800, "monolayers": 1},
        ...                              "drying": {"Bi": 12}})
        >>> p.resolve().provenance_table().set_index("variable").loc["S", "source"]
        'preset'
        """
        import pandas as pd

        return pd.DataFrame(list(self.provenance), columns=["variable", "value", "std", "unit", "source",
                                                            "origin", "method"])

    def to_dict(self) -> dict:
        """A JSON-ready summary: inputs, provenance and notes.

        Returns
        -------
        dict
            ``inputs`` (``{name: {value, std}}``), ``provenance``, ``notes``, ``H``, ``M``, ``t_wet_s``.

        Examples
        --------
        >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
        ...                              "geometry": {"packing_radius_um": 800, "monolayers": 1},
        ...                              "drying": {"Bi": 12}})
        >>> p.resolve().to_dict()["inputs"]["Bi"]
        {'value': 12.0, 'std': 0.0}
        """
        return {"inputs": {k: {"value": v, "std": s} for k, (v, s) in self.inputs.items()},
                "provenance": [dict(r) for r in self.provenance], "notes": list(self.notes),
                "H": self.H, "M": self.M, "t_wet_s": self.t_wet_s}


def _by_h_text(by_h: dict) -> str:
    """``"IC at H = 1, 2, RC at H = 3, 4"``, or ``"NC at H = 1, 2, 3, 4 (H does not change it here)"``."""
    groups = {}
    for h, r in by_h.items():
        groups.setdefault(r, []).append(f"{h:g}")
    text = ", ".join(f"{r} at H = {', '.join(hs)}" for r, hs in groups.items())
    return text + (" (H does not change it here)" if len(groups) == 1 else "")


def _regimes_by_h(st: StateVariables, H):
    from labkit.models import criteria

    out = {}
    for h in H:
        f = float(friction_parameter(st.M, st.F_fr_hat, h))  # eqn:f
        out[h] = str(criteria.predict_regime(st.S, st.Bi, st.delta_wet, f))
    return out


# --------------------------------------------------------------------------
# measurements: the summaries of labkit analyze and labkit beads
# --------------------------------------------------------------------------

def read_summary(summary, kind: str) -> tuple[dict, str]:
    """A ``summary.json`` as a dict, and a label of where it came from.

    Parameters
    ----------
    summary : dict, str or path-like
        The dict itself, a folder holding ``summary.json``, or the file.
    kind : {"analysis", "beads"}
        Which command wrote it (for the messages).

    Returns
    -------
    summary : dict
        The summary.
    origin : str
        The file's path, or ``"<kind> summary (dict)"``.

    Raises
    ------
    InputFileError
        If the file cannot be read or is not a JSON object.

    Examples
    --------
    >>> read_summary({"n_good": 3}, "beads")
    ({'n_good': 3}, 'beads summary (dict)')
    """
    if isinstance(summary, Mapping):
        return dict(summary), f"{kind} summary (dict)"
    p = Path(summary)
    if p.is_dir():
        p = p / "summary.json"
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputFileError(f"{kind} summary {str(p)!r} cannot be read ({exc}); give the -o folder of "
                             f"labkit {'analyze' if kind == 'analysis' else 'beads'}.") from None
    if not isinstance(data, dict):
        raise InputFileError(f"{kind} summary {str(p)!r} is not a JSON object; give the -o folder of labkit {kind}.")
    return data, str(p)


def _number(x, what, check=None):
    if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x):
        raise ParameterError(f"{what} must be a finite number, got {x!r}; re-run the command that wrote it.")
    if check is not None:
        check(float(x), name=what)
    return float(x)


#: Two-sided 95 % quantile of the standard normal law.
_Z95 = 1.959963984540054


def beads_uncertainty(mean: float, spread: float, n_good: int, M: float) -> float:
    """Standard deviation of a packing's mean bead property from a bead-sizing summary.

    The packing's value is the mean over its ``M`` beads; the sizing measured
    ``n_good`` other beads of the batch. With bead-to-bead spread ``s`` the two
    means differ by ``s sqrt(1/n + 1/M)``, inflated by ``t(0.975, n-1) / z(0.975)``
    so that the 95 % interval holds for few fits (docs/physics.md 18).

    Parameters
    ----------
    mean : float
        Mean over the good fits (only checked to be finite).
    spread : float
        Sample standard deviation over the good fits, >= 0.
    n_good : int
        Number of good fits, >= 2.
    M : float
        Beads in the packing, >= 1 (``inf`` leaves the sizing's term alone).

    Returns
    -------
    float
        The standard deviation used for the packing's value.

    Raises
    ------
    ParameterError
        If ``n_good < 2`` or a value is out of range.

    References
    ----------
    docs/physics.md 18.

    Examples
    --------
    >>> round(beads_uncertainty(1.325, 0.072, 14, 187), 4)
    0.022
    """
    from scipy.stats import t as student_t

    _number(mean, "mean")
    check_std(spread, "spread")
    checked("M", M, lo=1.0, fix="M counts the beads in the packing (inf: a packing not yet measured).")
    if isinstance(n_good, bool) or not isinstance(n_good, int | np.integer) or n_good < 2:
        raise ParameterError(f"n_good must be an integer >= 2 (a spread needs two good fits), got {n_good!r}; "
                             "size more beads with labkit beads.")
    k = student_t.ppf(0.975, n_good - 1) / _Z95  # small-sample 95 % interval
    return float(spread * math.sqrt(1.0 / n_good + 1.0 / M) * k)


def _beads_entry(beads, origin, key):
    e = beads.get(key)
    if not isinstance(e, Mapping) or "mean" not in e:
        raise ParameterError(f"beads summary {origin}: {key} must be {{mean, std}}, got {e!r}; give the -o "
                             "folder of labkit beads.")
    n = beads.get("n_good")
    mean = _number(e["mean"], f"beads summary {key}.mean", _CHECKS[key])
    if e.get("std") is None:
        raise ParameterError(f"beads summary {origin}: {key}.std is missing (n_good = {n!r}): a spread needs at "
                             "least two good fits; size more beads with labkit beads.")
    spread = _number(e["std"], f"beads summary {key}.std", check_std)
    if isinstance(n, bool) or not isinstance(n, int) or n < 2:
        raise ParameterError(f"beads summary {origin}: n_good must be an integer >= 2, got {n!r}; size more beads "
                             "with labkit beads.")
    return mean, spread, n


def _analysis_radius(analysis, origin):
    R = analysis.get("packing_radius_wet_um")
    if R is None:
        raise ParameterError(f"analysis summary {origin}: packing_radius_wet_um is missing or null (no pixel size "
                             "in the analysis); re-run labkit analyze with --pixel-size.")
    R = _number(R, "analysis summary packing_radius_wet_um", check_packing_radius_um)
    if analysis.get("packing_radius_wet_um_std") is not None:
        sd = _number(analysis["packing_radius_wet_um_std"], "analysis summary packing_radius_wet_um_std", check_std)
        how = "std from the analysis"
    else:
        px = (analysis.get("calibration") or {}).get("pixel_size_um")
        sd = _number(px, "analysis summary calibration.pixel_size_um", check_std) if px is not None else 0.0
        how = f"std one pixel ({sd:g} um)" if px is not None else "no std in the analysis (exact)"
    return R, sd, f"labkit analyze: outline radius of the wet state (packing_radius_wet_um); {how}"


def _analysis_biot(analysis, origin):
    b = analysis.get("biot")
    if not isinstance(b, Mapping) or b.get("Bi") is None:
        raise ParameterError(f"analysis summary {origin}: no designated biot.Bi; re-run labkit analyze with this "
                             "labkit version (and --protocol), or give drying.Bi or drying.h_um_s.")
    Bi = _number(b["Bi"], "analysis summary biot.Bi", check_Bi)
    if not math.isfinite(Bi):
        raise ParameterError(f"analysis summary {origin}: biot.Bi is infinite; give drying.Bi instead.")
    ci = b.get("ci95")
    method = str(b.get("method", "designated fit"))
    if ci is None:
        return Bi, 0.0, f"labkit analyze: biot.Bi ({method}); no ci95 in the analysis (exact)"
    if not isinstance(ci, list | tuple) or len(ci) != 2:
        raise ParameterError(f"analysis summary {origin}: biot.ci95 must be [low, high], got {ci!r}.")
    lo = _number(ci[0], "analysis summary biot.ci95[0]", check_Bi)
    hi = ci[1]
    if isinstance(hi, int | float) and math.isinf(hi):
        raise ParameterError(f"analysis summary {origin}: biot.ci95 = {list(ci)} is unbounded: the frames do not "
                             "bound Bi; give drying.Bi with a std instead.")
    hi = _number(hi, "analysis summary biot.ci95[1]", check_Bi)
    if not lo <= Bi <= hi:
        raise ParameterError(f"analysis summary {origin}: biot.ci95 = [{lo:g}, {hi:g}] does not contain biot.Bi = "
                             f"{Bi:g}; re-run labkit analyze.")
    if lo > 0:                                  # log-normal whose log-sd spans the interval (docs/physics.md 18)
        s = math.log(hi / lo) / (2 * _Z95)
        sd = Bi * math.sqrt(math.expm1(s * s))
    else:
        sd = (hi - lo) / (2 * _Z95)
    return Bi, sd, f"labkit analyze: biot.Bi ({method}); std from ci95 [{lo:.4g}, {hi:.4g}]"


def _analysis_t_wet(analysis, origin):
    biot = analysis.get("biot") if isinstance(analysis.get("biot"), Mapping) else {}
    for where, d in (("t_wet_s", analysis), ("biot.t_wet_s", biot), ("biot.model.t_wet_s", biot.get("model"))):
        if isinstance(d, Mapping) and d.get("t_wet_s") is not None:
            return _number(d["t_wet_s"], f"analysis summary {where}"), f"labkit analyze: {where}"
    raise ParameterError(f"analysis summary {origin}: no t_wet_s (time of the wet state); re-run labkit analyze "
                         "with this labkit version, or give imaging.t_wet_s in s.")


# --------------------------------------------------------------------------
# resolution
# --------------------------------------------------------------------------

def _row(variable, value, std, source, origin, method=""):
    return {"variable": variable, "value": value, "std": std, "unit": _UNITS.get(variable, ""), "source": source,
            "origin": origin, "method": method}


def _override_value(name, v):
    if name not in OVERRIDABLE:
        raise ParameterError(f"overrides: {name!r} cannot be overridden; allowed: {', '.join(OVERRIDABLE)}.")
    val, sd = (v if isinstance(v, tuple | list) else (v, 0.0))
    if name == "t_wet_s":
        return _number(val, "t_wet_s"), 0.0
    return float(_CHECKS[name](val, name=name)), float(check_std(sd, f"{name} std"))


def _radius(proto, an, an_origin, ov, rows, notes, *, required=True):
    g = proto.geometry
    if "packing_radius_um" in ov:
        R, R_sd = ov["packing_radius_um"]
        rows["packing_radius_um"] = _row("packing_radius_um", R, R_sd, "override", "caller")
        if g.packing_radius_um != "from_analysis" and _val(g.packing_radius_um) != R:
            notes.append(f"packing_radius_um = {R:g} um (override) replaces the protocol's "
                         f"{_val(g.packing_radius_um):g} um")
        return R, R_sd
    if g.packing_radius_um == "from_analysis":
        if an is None:
            if not required:
                return None, 0.0
            raise ParameterError(f"geometry.packing_radius_um is from_analysis: pass {_FLAG['analysis']}.")
        R, R_sd, how = _analysis_radius(an, an_origin)
        rows["packing_radius_um"] = _row("packing_radius_um", R, R_sd, "measured", an_origin, how)
        return R, R_sd
    R, R_sd = _val(g.packing_radius_um), _std(g.packing_radius_um)
    rows["packing_radius_um"] = _row("packing_radius_um", R, R_sd, "protocol", "geometry.packing_radius_um")
    if an is not None and isinstance(an.get("packing_radius_wet_um"), int | float):
        Ra = float(an["packing_radius_wet_um"])
        notes.append(f"the analysis measured a packing radius of {Ra:.4g} um ({100 * (Ra / R - 1):+.0f} % from "
                     f"the protocol's {R:g} um, which is used; write packing_radius_um: from_analysis to use the "
                     "measurement, and check that the analysis is of this experiment if they differ much)")
    return R, R_sd


def _materials(proto, bd, bd_origin, ov, R, rows, notes):
    """Material entries ``{key: (value, std, source, origin)}``, the nominal M and the fixed M (or None)."""
    ent = proto.material.entries()
    if proto.substrate.F_fr_hat is not None:
        ent["F_fr_hat"] = (_val(proto.substrate.F_fr_hat), _std(proto.substrate.F_fr_hat), "protocol",
                           "substrate.F_fr_hat")
    for k in _MATERIAL_KEYS:
        if k in ov:
            old = ent[k][0]
            if isinstance(old, str) or old != ov[k][0]:
                notes.append(f"{k} = {ov[k][0]:g} (override) replaces the {ent[k][2]}'s "
                             f"{old if isinstance(old, str) else format(old, 'g')}")
            ent[k] = (*ov[k], "override", "caller")
    measured = {}
    for k in _BEADS_KEYS:
        if isinstance(ent[k][0], str):
            if bd is None:
                raise ParameterError(f"material.{k} is from_beads: pass {_FLAG['beads']}.")
            measured[k] = _beads_entry(bd, bd_origin, k)
            ent[k] = (measured[k][0], measured[k][1], "measured", bd_origin)
        elif bd is not None and isinstance(bd.get(k), Mapping) and isinstance(bd[k].get("mean"), int | float):
            sd = bd[k].get("std")
            spread = f", spread {sd:.3g}" if isinstance(sd, int | float) else ""
            notes.append(f"the beads measured {k} = {bd[k]['mean']:.4g}{spread}; the {ent[k][2]}'s {ent[k][0]:g} "
                         f"is used (write {k}: from_beads to use it)")
    M_fixed = ov["M"][0] if "M" in ov else proto.geometry.M
    if M_fixed is not None:
        M_nom = float(check_M(M_fixed))
        rows["M"] = _row("M", M_nom, 0.0, "override" if "M" in ov else "protocol",
                         "caller" if "M" in ov else "geometry.M")
        if rows.get("packing_radius_um", {}).get("source") in ("measured", "override"):
            notes.append(f"M = {M_nom:g} is fixed (geometry.M): the packing radius does not change it")
    elif R is not None:
        M_nom = float(monolayer_bead_count(R, ent["R_wet_um"][0]))
        rows["M"] = _row("M", M_nom, None, "derived", "packing_radius_um, R_wet_um",
                         "hexagonal monolayer bead count (monolayer_bead_count)")
    else:
        M_nom = math.inf                   # packing not yet measured: the beads' term alone (docs/physics.md 18)
    for k, (mean, spread, n) in measured.items():
        sd = beads_uncertainty(mean, spread, n, M_nom)
        ent[k] = (mean, sd, "measured", bd_origin)
        rows[k] = _row(k, mean, sd, "measured", bd_origin,
                       f"labkit beads: mean of n_good = {n} swelling fits, spread {spread:.4g}; std = spread "
                       "sqrt(1/n_good + 1/M) t95/z95 (uncertainty of the packing's mean, docs/physics.md 18)")
    for k in _MATERIAL_KEYS:
        if k not in rows:
            v, sd, src, origin = ent[k]
            rows[k] = _row(k, v, sd, src, origin)
    return ent, M_nom, (None if M_fixed is None else M_nom)


def _drying(proto, an, an_origin, ov, ent, rows, notes):
    d = proto.drying
    if "Bi" in ov and "h_um_s" in ov:
        raise ParameterError("overrides: give Bi or h_um_s, not both.")
    key = next((k for k in ("Bi", "h_um_s", "flow_ml_min") if k in ov), None)
    if key == "flow_ml_min" and (d is None or d.air_flow is None):
        raise ParameterError("overrides: flow_ml_min needs a protocol with drying.air_flow (its calibration).")
    if key is not None:
        rows[key] = _row(key, *ov[key], "override", "caller")
        notes.append(f"{key} = {ov[key][0]:g} (override) replaces the protocol's drying")
        return key, ov[key]
    if d is None or d.Bi == "from_analysis":
        if an is None:
            where = "there is no drying section" if d is None else "drying.Bi is from_analysis"
            raise ParameterError(f"{where}, so Bi comes from the analysis: pass {_FLAG['analysis']}, or give "
                                 "drying.h_um_s, drying.Bi or drying.air_flow.")
        Bi, sd, how = _analysis_biot(an, an_origin)
        rows["Bi"] = _row("Bi", Bi, sd, "measured", an_origin, how)
        _check_biot_inputs(an.get("biot"), ent, notes)
        return "Bi", (Bi, sd)
    if d.air_flow is not None:
        fl = d.air_flow.flow_ml_min
        key, value = "flow_ml_min", (_val(fl), _std(fl))
        rows[key] = _row(key, *value, "protocol", "drying.air_flow.flow_ml_min",
                         "h from the air-flow calibration (log-log interpolation)")
    else:
        key = "h_um_s" if d.h_um_s is not None else "Bi"
        spec = getattr(d, key)
        value = (_val(spec), _std(spec))
        rows[key] = _row(key, *value, "protocol", f"drying.{key}")
    if an is not None and isinstance(an.get("biot"), Mapping) and isinstance(an["biot"].get("Bi"), int | float):
        notes.append(f"the analysis measured Bi = {an['biot']['Bi']:.4g}; the protocol's drying.{key} is used "
                     "(leave out the drying section, or write Bi: from_analysis, to use it)")
    return key, value


def _t_wet(proto, an, an_origin, ov, rows):
    im = proto.imaging.t_wet_s
    if "t_wet_s" in ov:
        t = ov["t_wet_s"][0]
        rows["t_wet_s"] = _row("t_wet_s", t, 0.0, "override", "caller")
    elif im == "from_analysis":
        if an is None:
            raise ParameterError(f"imaging.t_wet_s is from_analysis: pass {_FLAG['analysis']}.")
        t, how = _analysis_t_wet(an, an_origin)
        rows["t_wet_s"] = _row("t_wet_s", t, None, "measured", an_origin, how)
    elif im is not None:
        t = float(im)
        rows["t_wet_s"] = _row("t_wet_s", t, 0.0, "protocol", "imaging.t_wet_s")
    else:
        t = None
    return t


def _resolve(proto: Protocol, analysis, beads, overrides: dict, *, partial: bool = False):
    notes, rows = [], {}
    ov = {k: _override_value(k, v) for k, v in overrides.items()}
    an, an_origin = read_summary(analysis, "analysis") if analysis is not None else (None, None)
    bd, bd_origin = read_summary(beads, "beads") if beads is not None else (None, None)
    # geometry first: the beads' uncertainty depends on the packing's bead count
    R, R_sd = _radius(proto, an, an_origin, ov, rows, notes, required=not partial)
    ent, _, M_fixed = _materials(proto, bd, bd_origin, ov, R, rows, notes)
    material = _material(proto.material, ent)
    if partial:                                             # Protocol.material_resolved(beads)
        return material
    inputs = {k: (ent[k][0], ent[k][1]) for k in _MATERIAL_KEYS}
    inputs["packing_radius_um"] = (R, R_sd)
    key, value = _drying(proto, an, an_origin, ov, ent, rows, notes)
    inputs[key] = value
    t_wet = _t_wet(proto, an, an_origin, ov, rows)
    # H: required for a prediction (issue 16); the error shows its effect
    H = ov["monolayers"][0] if "monolayers" in ov else proto.geometry.monolayers
    res = ResolvedProtocol(protocol=proto, material=material, inputs=inputs, packing_radius_um=R, M=M_fixed,
                           H=1.0 if H is None else float(H), drying=key, t_wet_s=t_wet)
    st = res.state()
    if H is None:
        by_h = _regimes_by_h(st, (1, 2, 3, 4))
        raise ParameterError(
            "geometry.monolayers must be given for a prediction (H >= 1, the number of bead layers; CLI "
            f"--monolayers), got none: f = sqrt(M) F_fr_hat / H = {st.f:.4g} / H scales as 1/H, and here the "
            f"regime is {_by_h_text(by_h)}. Write monolayers: 1 for a monolayer between two plates."
        )
    rows["monolayers"] = _row("monolayers", float(H), 0.0, "override" if "monolayers" in ov else "protocol",
                              "caller" if "monolayers" in ov else "geometry.monolayers")
    derived = [_row("f", st.f, None, "derived", "M, F_fr_hat, monolayers", "f = sqrt(M) F_fr_hat / H (eqn:f)")]
    if key != "Bi":
        derived.append(_row("Bi", st.Bi, None, "derived", f"{key}, packing_radius_um, D_wet_cm2_s, S, delta_wet",
                            "Bi = biot_continuum_to_dem(h R_pack / D_wet) (eqn:bc; docs/physics.md 10)"))
    order = [*_MATERIAL_KEYS, "packing_radius_um", "M", "monolayers", "h_um_s", "flow_ml_min", "Bi", "t_wet_s"]
    prov = tuple([rows[k] for k in order if k in rows] + derived)
    return replace(res, provenance=prov, notes=tuple(notes))


def _check_biot_inputs(biot, ent, notes):
    """Note when the analysis derived its Bi with another material than the prediction's, or flags its fit."""
    biot = biot or {}
    quality = biot.get("fit_quality")
    if isinstance(quality, Mapping) and quality.get("good") is False:
        notes.append("the analysis flags its Bi fit as poor (biot.fit_quality.good = false): treat Bi with care")
    for block in ("inputs", "model"):
        used = biot.get(block)
        if not isinstance(used, Mapping):
            continue
        for k in ("S", "delta_wet", "D_wet_cm2_s"):
            v = used.get(k)
            if isinstance(v, int | float) and not math.isclose(v, ent[k][0], rel_tol=1e-6):
                notes.append(f"the analysis derived Bi with {k} = {v:g}, the prediction uses {k} = {ent[k][0]:g}: "
                             "re-run labkit analyze with the same protocol (and --beads) so that they agree")


# --------------------------------------------------------------------------
# loading
# --------------------------------------------------------------------------

def load_protocol(path: str | os.PathLike) -> Protocol:
    """Read and validate a protocol YAML file.

    Parameters
    ----------
    path : str or path-like
        The YAML file.

    Returns
    -------
    Protocol
        The validated protocol (``from_analysis`` / ``from_beads`` fields are
        filled later, by :meth:`Protocol.resolve`).

    Raises
    ------
    InputFileError
        If the file is missing or not YAML.
    ParameterError
        Naming the key, if a value is wrong or unknown.

    Examples
    --------
    >>> import labkit, pathlib
    >>> path = pathlib.Path(labkit.__file__).parents[1] / "protocols" / "sephadex_g50f_disk.yaml"
    >>> load_protocol(path).geometry.monolayers
    1.0
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputFileError(f"protocol {str(path)!r} cannot be read: {exc.strerror or exc}.") from None
    except UnicodeDecodeError:
        raise InputFileError(f"protocol {str(path)!r} is not UTF-8 text (a binary file, or another encoding); "
                             "give the YAML protocol, saved as UTF-8.") from None
    try:
        data = yaml.safe_load(text)
    except RecursionError:
        raise InputFileError(f"protocol {str(path)!r} is nested too deeply to be a protocol; give the YAML "
                             "protocol (see protocols/).") from None
    except yaml.YAMLError as exc:
        line = getattr(getattr(exc, "problem_mark", None), "line", None)
        where = f" at line {line + 1}" if line is not None else ""
        raise InputFileError(f"protocol {str(path)!r} is not valid YAML{where}; fix the syntax.") from None
    if not isinstance(data, dict):
        raise InputFileError(f"protocol {str(path)!r} must be a YAML mapping with keys material, geometry, drying.")
    try:
        proto = Protocol.model_validate(data)
    except ValidationError as exc:
        raise ParameterError(f"protocol {str(path)!r}: {_describe(exc)}.") from None
    except LabkitError as exc:
        raise ParameterError(f"protocol {str(path)!r}: {exc}") from None
    return proto


def _describe(exc: ValidationError) -> str:
    errs = exc.errors()
    # a misspelt key explains the rest; else the most specific error (within a value that may be a
    # number, {value, std} or a marker, the branch that got furthest)
    err = next((e for e in errs if e["type"] == "extra_forbidden"), None)
    if err is None:
        err = next((e for e in errs if e["type"] == "value_error"), max(errs, key=lambda e: len(e["loc"])))
    key = ".".join(str(p) for p in err["loc"] if not _is_tag(p)) or "(top level)"
    msg = err["msg"].removeprefix("Value error, ")
    markers = [e for e in errs if e["type"] == "literal_error" and _key(e) == key]
    if markers and err["type"] != "value_error":         # a misspelt marker: say what the key accepts
        expected = " or ".join(str(e["ctx"]["expected"]) for e in markers)
        measured = any("Measured" in e["loc"] for e in errs if _key(e).startswith(key))
        forms = ["a number", *(["{value: ..., std: ...}"] if measured else []), expected]
        msg = f"must be {', '.join(forms[:-1])} or {forms[-1]}, got {err['input']!r}"
    if err["type"] == "extra_forbidden":
        msg = "unknown key; check its spelling and unit suffix"
        model = _model_at(err["loc"][:-1])
        name = str(err["loc"][-1])
        known = sorted(model.model_fields) if model is not None else []
        with_unit = [k for k in known if k.startswith(name + "_")]
        if with_unit:
            msg = f"unknown key; give the unit in the key: {' or '.join(with_unit)}"
        elif known:
            msg += f" (allowed here: {', '.join(known)})"
    return f"{key}: {msg.rstrip('.')}"


def _key(err) -> str:
    return ".".join(str(p) for p in err["loc"] if not _is_tag(p)) or "(top level)"


def _is_tag(p) -> bool:
    """A pydantic union-branch tag in an error location (``float``, ``Measured``, ``literal[...]``)."""
    return isinstance(p, str) and (p in {"float", "int", "Measured", "str", "none", "AirFlowSpec", "DryingSpec"}
                                   or p.startswith("literal["))


def _model_at(loc):
    """The pydantic model that sits at ``loc`` (a path of field names) in `Protocol`, or None."""
    model = Protocol
    for part in (p for p in loc if not _is_tag(p)):
        if not isinstance(part, str) or model is None or part not in model.model_fields:
            return None
        ann = model.model_fields[part].annotation
        cands = [ann, *getattr(ann, "__args__", ())]
        model = next((c for c in cands if isinstance(c, type) and issubclass(c, BaseModel)), None)
    return model
