"""Experiment protocols: YAML files validated with pydantic.

A protocol names the material (a preset, optionally with overrides), the
geometry, the drying condition (a mass-transfer coefficient, a Biot number, or an
air flow with its calibration), the substrate friction, the imaging calibration
and the analysis settings; see ``protocols/``. Units are in the key names. A
measured value may carry its spread, ``{value: 8.6e-7, std: 6.2e-7}``; a plain
number is exact. An unknown key, or a key without its unit, is an error naming
the key.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from labkit.errors import InputFileError, LabkitError, ParameterError
from labkit.params import Material, StateVariables, get_material, state_variables

__all__ = ["Protocol", "Measured", "load_protocol"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Measured(_Strict):
    """A measured value with its standard deviation (same unit as the key it sits under)."""

    value: float
    std: float = Field(0.0, ge=0)


Num = float | Measured
"""A plain number (exact) or ``{value: ..., std: ...}`` (a measurement with its 1-sigma spread)."""


def _val(x):
    return None if x is None else (x.value if isinstance(x, Measured) else float(x))


def _std(x):
    return x.std if isinstance(x, Measured) else 0.0


class MaterialSpec(_Strict):
    """A preset and/or explicit values (explicit values override the preset, with their own std: a
    plain number is taken as exact)."""

    preset: str | None = None
    R_wet_um: Num | None = None
    S: Num | None = None
    D_wet_cm2_s: Num | None = None
    delta_wet: Num | None = None
    F_fr_hat: Num | None = None
    gamma_n_m: float | None = Field(None, gt=0)

    @field_validator("R_wet_um", "S", "D_wet_cm2_s", "delta_wet", "F_fr_hat")
    @classmethod
    def _range(cls, v, info):
        lo, hi, lo_open = {"R_wet_um": (0, None, True), "S": (1, None, True), "D_wet_cm2_s": (0, None, True),
                           "delta_wet": (0, 2, True), "F_fr_hat": (0, None, False)}[info.field_name]
        x = _val(v)
        if x is None:
            return v
        if not np.isfinite(x) or (x <= lo if lo_open else x < lo) or (hi is not None and x >= hi):
            rng = f"{'>' if lo_open else '>='} {lo}" + (f" and < {hi}" if hi is not None else "")
            raise ValueError(f"must be {rng}, got {x}")
        return v

    def resolve(self) -> Material:
        given = {k: v for k, v in self.model_dump(exclude={"preset"}, exclude_none=True).items()}
        values = {}
        for k in given:
            v = getattr(self, k)
            values[k] = _val(v)
            if k != "gamma_n_m":
                values[f"{k}_std"] = _std(v)
        if self.preset is not None:
            base = get_material(self.preset).to_dict()
            base.update(values)
            return Material(**base)
        missing = [k for k in ("R_wet_um", "S", "D_wet_cm2_s", "delta_wet", "F_fr_hat") if k not in values]
        if missing:
            raise ParameterError(
                f"material: give a preset or all of R_wet_um, S, D_wet_cm2_s, delta_wet, F_fr_hat; missing {missing}."
            )
        return Material(name="custom", **values)


class GeometrySpec(_Strict):
    """``packing_radius_um``: a value, ``{value, std}``, or ``from_analysis`` (the wet radius that
    ``labkit analyze`` measured); ``monolayers`` H; ``M`` beads (default: from the radii)."""

    packing_radius_um: Num | Literal["from_analysis"]
    monolayers: float = Field(1.0, ge=1)
    M: float | None = Field(None, ge=1)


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


class DryingSpec(_Strict):
    """Exactly one of ``h_um_s`` (mass-transfer coefficient), ``Bi`` (the paper's) or ``air_flow``."""

    h_um_s: Num | None = None
    Bi: Num | None = None
    air_flow: AirFlowSpec | None = None

    @model_validator(mode="after")
    def _one(self):
        if sum(v is not None for v in (self.h_um_s, self.Bi, self.air_flow)) != 1:
            raise ValueError("give exactly one of h_um_s (mass-transfer coefficient, um/s), Bi and air_flow")
        for name in ("h_um_s", "Bi"):
            v = _val(getattr(self, name))
            if v is not None and v < 0:
                raise ValueError(f"{name} must be >= 0")
        return self

    def h_nominal(self):
        if self.air_flow is not None:
            return float(self.air_flow.calibration.h_at(_val(self.air_flow.flow_ml_min)))
        return _val(self.h_um_s)


class SubstrateSpec(_Strict):
    F_fr_hat: Num | None = None
    name: str | None = None


class ImagingSpec(_Strict):
    """Calibration of the time-lapse (overrides the file's metadata)."""

    pixel_size_um: float | None = Field(None, gt=0)
    interval_s: float | None = Field(None, gt=0)
    channel: int | Literal["grey"] | None = None


class AnalysisSpec(_Strict):
    """Settings of ``labkit analyze`` (its option names)."""

    polarity: Literal["auto", "bright", "dark"] = "auto"
    ring: float = Field(0.9, gt=0, lt=1)
    split: float = Field(0.9, gt=0, lt=1)
    close_px: int = Field(2, ge=0)
    min_crack_deg: float = Field(1.0, ge=0)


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
    """A drying experiment: material, geometry, drying, substrate, imaging and analysis settings."""

    name: str = ""
    description: str = ""
    material: MaterialSpec
    geometry: GeometrySpec
    drying: DryingSpec
    substrate: SubstrateSpec = SubstrateSpec()
    imaging: ImagingSpec = ImagingSpec()
    analysis: AnalysisSpec = AnalysisSpec()
    beads: BeadsSpec = BeadsSpec()
    uncertainty: UncertaintySpec = UncertaintySpec()

    def material_resolved(self) -> Material:
        return self.material.resolve()

    def packing_radius(self, measured_um: float | None = None) -> tuple[float, float]:
        """``(value, std)`` of the packing radius, um; ``measured_um`` serves ``from_analysis``."""
        g = self.geometry.packing_radius_um
        if g == "from_analysis":
            if measured_um is None:
                raise ParameterError("geometry.packing_radius_um is 'from_analysis': give the analysis "
                                     "(labkit predict --analysis DIR, labkit report) or a value in um.")
            return float(measured_um), 0.0
        if measured_um is not None:
            return float(measured_um), 0.0
        return _val(g), _std(g)

    def state(self, packing_radius_um: float | None = None) -> StateVariables:
        """The state variables (S, Bi, delta_wet, f) at the nominal values."""
        R, _ = self.packing_radius(packing_radius_um)
        h = self.drying.h_nominal()
        return state_variables(
            self.material_resolved(),
            packing_radius_um=R,
            h_um_s=h,
            Bi=None if h is not None else _val(self.drying.Bi),
            F_fr_hat=_val(self.substrate.F_fr_hat),
            monolayers=self.geometry.monolayers,
            M=self.geometry.M,
        )

    def uncertain_inputs(self, packing_radius_um: float | None = None) -> dict:
        """Every input of the state variables as ``name: (value, std)`` (std 0 when exact)."""
        m = self.material_resolved()
        out = {k: (getattr(m, k), getattr(m, f"{k}_std")) for k in ("R_wet_um", "S", "D_wet_cm2_s", "delta_wet")}
        out["packing_radius_um"] = self.packing_radius(packing_radius_um)
        if self.substrate.F_fr_hat is not None:
            out["F_fr_hat"] = (_val(self.substrate.F_fr_hat), _std(self.substrate.F_fr_hat))
        else:
            out["F_fr_hat"] = (m.F_fr_hat, m.F_fr_hat_std)
        d = self.drying
        if d.air_flow is not None:
            out["flow_ml_min"] = (_val(d.air_flow.flow_ml_min), _std(d.air_flow.flow_ml_min))
        elif d.h_um_s is not None:
            out["h_um_s"] = (_val(d.h_um_s), _std(d.h_um_s))
        else:
            out["Bi"] = (_val(d.Bi), _std(d.Bi))
        return out


def load_protocol(path: str | os.PathLike) -> Protocol:
    """Read and validate a protocol YAML file.

    Raises :class:`InputFileError` if the file is missing or not YAML, and
    :class:`ParameterError` naming the key if a value is wrong or unknown.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputFileError(f"protocol {str(path)!r} cannot be read: {exc.strerror or exc}.") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        line = getattr(getattr(exc, "problem_mark", None), "line", None)
        where = f" at line {line + 1}" if line is not None else ""
        raise InputFileError(f"protocol {str(path)!r} is not valid YAML{where}; fix the syntax.") from None
    if not isinstance(data, dict):
        raise InputFileError(f"protocol {str(path)!r} must be a YAML mapping with keys material, geometry, drying.")
    try:
        proto = Protocol.model_validate(data)
        proto.material_resolved()
    except ValidationError as exc:
        errs = exc.errors()
        # a misspelt key explains the rest; else the most specific error (within a value that may be a
        # number or {value, std}, the branch that got furthest)
        err = next((e for e in errs if e["type"] == "extra_forbidden"), max(errs, key=lambda e: len(e["loc"])))
        key = ".".join(str(p) for p in err["loc"] if p not in _UNION_TAGS) or "(top level)"
        msg = err["msg"]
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
        raise ParameterError(f"protocol {str(path)!r}: {key}: {msg}.") from None
    except LabkitError as exc:
        raise ParameterError(f"protocol {str(path)!r}: {exc}") from None
    return proto


_UNION_TAGS = {"float", "int", "Measured", "str", "literal['from_analysis']", "AirFlowSpec", "none"}


def _model_at(loc):
    """The pydantic model that sits at ``loc`` (a path of field names) in `Protocol`, or None."""
    model = Protocol
    for part in (p for p in loc if p not in _UNION_TAGS):
        if not isinstance(part, str) or model is None or part not in model.model_fields:
            return None
        ann = model.model_fields[part].annotation
        cands = [ann, *getattr(ann, "__args__", ())]
        model = next((c for c in cands if isinstance(c, type) and issubclass(c, BaseModel)), None)
    return model
