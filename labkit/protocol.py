"""Experiment protocols: YAML files validated with pydantic.

A protocol names the material (a preset, optionally with overrides), the
geometry, the drying condition and the substrate friction; see
``protocols/sephadex_g50f_disk.yaml``. Units are in the key names. An unknown key
is an error naming the key.
"""

from __future__ import annotations

import os
from pathlib import Path

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from labkit.errors import InputFileError, LabkitError, ParameterError
from labkit.params import Material, StateVariables, get_material, state_variables

__all__ = ["Protocol", "load_protocol"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class MaterialSpec(_Strict):
    """A preset and/or explicit values (explicit values override the preset)."""

    preset: str | None = None
    R_wet_um: float | None = Field(None, gt=0)
    S: float | None = Field(None, gt=1)
    D_wet_cm2_s: float | None = Field(None, gt=0)
    delta_wet: float | None = Field(None, gt=0, lt=2)
    F_fr_hat: float | None = Field(None, ge=0)
    gamma_n_m: float | None = Field(None, gt=0)

    def resolve(self) -> Material:
        values = {k: v for k, v in self.model_dump().items() if k != "preset" and v is not None}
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
    packing_radius_um: float = Field(gt=0)
    monolayers: float = Field(1.0, ge=1)
    M: float | None = Field(None, ge=1)


class DryingSpec(_Strict):
    h_um_s: float | None = Field(None, ge=0)
    Bi: float | None = Field(None, ge=0)

    @model_validator(mode="after")
    def _one(self):
        if (self.h_um_s is None) == (self.Bi is None):
            raise ValueError("give exactly one of h_um_s (mass-transfer coefficient, um/s) and Bi")
        return self


class SubstrateSpec(_Strict):
    F_fr_hat: float | None = Field(None, ge=0)
    name: str | None = None


class Protocol(_Strict):
    """A drying experiment: material, geometry, drying and substrate."""

    name: str = ""
    description: str = ""
    material: MaterialSpec
    geometry: GeometrySpec
    drying: DryingSpec
    substrate: SubstrateSpec = SubstrateSpec()

    def material_resolved(self) -> Material:
        return self.material.resolve()

    def state(self) -> StateVariables:
        """The state variables (S, Bi, delta_wet, f) of this protocol."""
        return state_variables(
            self.material_resolved(),
            packing_radius_um=self.geometry.packing_radius_um,
            h_um_s=self.drying.h_um_s,
            Bi=self.drying.Bi,
            F_fr_hat=self.substrate.F_fr_hat,
            monolayers=self.geometry.monolayers,
            M=self.geometry.M,
        )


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
        err = exc.errors()[0]
        key = ".".join(str(p) for p in err["loc"]) or "(top level)"
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key; check its spelling and unit suffix"
        raise ParameterError(f"protocol {str(path)!r}: {key}: {msg}.") from None
    except LabkitError as exc:
        raise ParameterError(f"protocol {str(path)!r}: {exc}") from None
    return proto
