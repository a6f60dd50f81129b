"""``labkit.predict``: the crack regime before an experiment, with its uncertainty (``labkit predict``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from labkit.workflows._base import Result, version, write_json

__all__ = ["Prediction", "predict"]


@dataclass(frozen=True)
class Prediction(Result):
    """A predicted regime: the point estimate, the borders, and where a protocol gives spreads, the probabilities.

    Attributes
    ----------
    point : labkit.models.criteria.Prediction
        The regime at the nominal state, the four borders (eqn:Smin, eqn:SIC,
        eqn:BiRC, eqn:BiIC) and the margins to them.
    inputs : dict or None
        The physical inputs behind the state variables (material, packing
        radius, drying, friction), when they came from a protocol or preset.
    source : str
        Where the state variables came from.
    monte_carlo : dict or None
        P(NC), P(RC), P(IC) over the protocol's measured spreads, the 95 %
        ranges of the state variables and the inputs that matter most.
    solve : dict or None
        The inverse question: where the target regime holds.
    notes : tuple of str
        What the inputs did (overrides of the protocol's values, measurements not used).
    provenance : tuple of dict
        With a protocol: each input's value, spread and source (measured, protocol,
        preset, override), as :attr:`labkit.protocol.ResolvedProtocol.provenance`.
    """

    point: object
    inputs: dict | None = None
    source: str = ""
    monte_carlo: dict | None = None
    solve: dict | None = None
    notes: tuple = ()
    _inputs_files: tuple = field(default=(), repr=False)
    provenance: tuple = ()

    @property
    def regime(self) -> str:
        """The regime at the nominal state (point estimate)."""
        return self.point.regime

    @property
    def probabilities(self) -> dict | None:
        """``{"NC": p, "RC": p, "IC": p}`` from the Monte Carlo, or None without one."""
        return None if self.monte_carlo is None else dict(self.monte_carlo["P"])

    @property
    def most_probable(self) -> str:
        """The most probable regime (the point estimate's without a Monte Carlo)."""
        P = self.probabilities
        return self.regime if P is None else max(P, key=P.get)

    @property
    def summary(self) -> dict:
        """Everything as plain JSON types (infinite borders as null)."""
        from labkit._json import json_clean

        out = dict(self.point.to_dict())
        out["most_probable_regime"] = self.most_probable
        out["labkit_version"] = version()
        if self.inputs is not None:
            out["inputs"] = self.inputs
            out["source"] = self.source
        if self.monte_carlo is not None:
            out["monte_carlo"] = {k: v for k, v in self.monte_carlo.items() if k != "point"}
        if self.solve is not None:
            out["solve"] = {k: v for k, v in self.solve.items() if k not in ("grid", "regime")}
        out["notes"] = list(self.notes)
        if self.provenance:
            out["provenance"] = list(self.provenance)
        return json_clean(out)

    def plot_state_diagram(self):
        """The S-Bi state diagram of Fig. 4 at this delta_wet and f, with the point (and the Monte Carlo cloud)."""
        import math

        from labkit.plot import diagrams

        p = self.point
        S = min(p.S, 10.0)                                  # the diagram's axes end; the point is drawn at the edge
        Bi = min(p.Bi, 1e6) if math.isfinite(p.Bi) else 1e6
        return diagrams.state_diagram(
            p.delta_wet, min(p.f, 1e3), S_range=(1.0, max(2.0, 1.1 * S)),
            Bi_range=(min(1e-2, Bi / 3) if Bi > 0 else 1e-2, max(1e3, 3 * Bi)),
            point={"S": S, "Bi": max(Bi, 1e-12), "label": f"this packing: {p.regime}"},
        )

    def plot_3d(self):
        """The 3-D diagram of Fig. 5a with the point, a matplotlib Figure."""
        import math

        from labkit.plot import diagrams

        p = self.point
        S, f = min(p.S, 10.0), min(p.f, 1e3)
        Bi = min(p.Bi, 1e6) if math.isfinite(p.Bi) else 1e6
        return diagrams.state_diagram_3d(p.delta_wet, S_range=(1.0, max(2.0, 1.1 * S)),
                                         f_range=(0.0, max(2.0, 1.2 * f)),
                                         point={"S": S, "Bi": max(Bi, 1e-12), "f": f})

    def save_plot(self, path, *, kind="state"):
        """Write the state diagram (``kind="state"``) or the 3-D diagram (``"3d"``) to ``path`` (PNG/PDF/SVG)."""
        from labkit.plot.diagrams import save_figure as save

        check_plot_path(path)
        fig = self.plot_state_diagram() if kind == "state" else self.plot_3d()
        save(fig, path, inputs=self._inputs_files)

    def _write_into(self, folder: Path) -> None:
        write_json(folder / "prediction.json", self.summary)


def predict(*, S=None, Bi=None, delta_wet=None, f=None, protocol=None, material=None, packing_radius_um=None,
            h_um_s=None, F_fr=None, monolayers=None, mc=None, analysis=None, beads=None, target=None, solve=None,
            solve_range=None) -> Prediction:
    """Predict the crack regime (NC, RC or IC) before an experiment, or from its first measurements.

    Give the four state variables, or a ``protocol``, or a ``material``
    preset with ``packing_radius_um``, ``h_um_s`` (or ``Bi``) and
    ``monolayers``. Beside a protocol, a physical input given here
    (``packing_radius_um``, ``h_um_s``, ``Bi``, ``S``, ``delta_wet``, ``F_fr``,
    ``monolayers``) replaces the protocol's value, in the point estimate and
    the Monte Carlo alike, and a note says so; the measurements of an
    ``analysis`` and of ``beads`` fill the protocol's ``from_analysis`` and
    ``from_beads`` fields with their uncertainties.

    Parameters
    ----------
    S, Bi, delta_wet, f : float, optional
        The state variables: shrink ratio (eqn:S), Biot number (the paper's),
        wet precompression (eqn:deltawet) and friction parameter (eqn:f).
    protocol : str, Path or Protocol, optional
        An experiment protocol (YAML; see ``protocols/``).
    material : str, optional
        A material preset, e.g. ``"sephadex-g50f"``.
    packing_radius_um, h_um_s : float, optional
        Wet packing radius (um) and mass-transfer coefficient of the periphery (um/s).
    F_fr, monolayers : float, optional
        Bead friction threshold F_fr_hat (eqn:Ffrhat) and the number of
        monolayers H (required with a material: f scales as 1/H).
    mc : int, optional
        Monte Carlo draws over the protocol's spreads (default the protocol's; 0: off).
    analysis : str, Path or dict, optional
        A ``labkit analyze`` folder (or its summary): the measured wet packing
        radius, Biot number and wet-state time.
    beads : str, Path or dict, optional
        A ``labkit beads`` folder (or its summary): the measured S, R_wet and D_wet.
    target, solve, solve_range : optional
        The inverse question: the regime wanted, the input to scan
        (``"packing_radius_um"``, ``"h_um_s"`` or ``"Bi"``) and the range.

    Returns
    -------
    Prediction

    Raises
    ------
    ParameterError
        Missing or contradictory inputs, or a value out of range.

    References
    ----------
    Cho et al. (2019), sec:criteria: eqn:Smin, eqn:SIC, eqn:BiRC, eqn:BiIC.

    Examples
    --------
    >>> import labkit
    >>> labkit.predict(S=1.4, Bi=3, delta_wet=0.22, f=0.3).regime
    'RC'
    """
    from labkit.errors import ParameterError
    from labkit.models import criteria
    from labkit.params import get_material, state_variables

    if protocol is not None and material is not None:
        raise ParameterError("give either protocol (--protocol) or material (--material), not both.")
    if (target is None) != (solve is None):
        raise ParameterError("target and solve (--target, --solve) go together: the regime wanted and the input "
                             "to scan.")
    if solve_range is not None and solve is None:
        raise ParameterError("solve_range (--range) needs solve (--solve) and target (--target).")
    if (target or mc) and protocol is None:
        raise ParameterError("mc, target and solve (--mc, --target, --solve) need a protocol (--protocol): the "
                             "inputs and their uncertainties.")
    if (analysis is not None or beads is not None) and protocol is None:
        raise ParameterError("analysis and beads (--analysis, --beads) need a protocol (--protocol): the material "
                             "and drying of that experiment, with fields marked from_analysis or from_beads.")
    notes = []
    derived = resolved = None
    source = ""
    files = ()
    if protocol is not None:
        proto, files = _load(protocol)
        if f is not None:
            raise ParameterError("f (--f) cannot be combined with a protocol: f follows from the protocol's "
                                 "friction and monolayers; give F_fr (--F-fr) or monolayers (--monolayers).")
        given = {"packing_radius_um": packing_radius_um, "h_um_s": h_um_s, "Bi": Bi, "S": S, "delta_wet": delta_wet,
                 "F_fr_hat": F_fr, "monolayers": monolayers}
        given = {k: v for k, v in given.items() if v is not None}
        if "h_um_s" in given and "Bi" in given:
            raise ParameterError("give h_um_s (--h-um-s) or Bi (--Bi) beside a protocol, not both.")
        resolved = proto.resolve(analysis=analysis, beads=beads, overrides=given)
        notes += [f"{k} = {v:g} given: replaces the protocol's value (exact, no spread)" for k, v in given.items()]
        notes += list(resolved.notes)
        derived = resolved.state()
        S, Bi, delta_wet, f = derived.S, derived.Bi, derived.delta_wet, derived.f
        source = f"protocol {protocol}" if isinstance(protocol, str | Path) else "protocol"
    elif material is not None:
        if packing_radius_um is None:
            raise ParameterError("material (--material) needs packing_radius_um (--packing-radius-um), the wet "
                                 "packing radius in um.")
        derived = state_variables(get_material(material), packing_radius_um=packing_radius_um, h_um_s=h_um_s,
                                  Bi=None if h_um_s is not None else Bi, F_fr_hat=F_fr, monolayers=monolayers)
        S = derived.S if S is None else S
        Bi = derived.Bi if Bi is None or h_um_s is not None else Bi
        delta_wet = derived.delta_wet if delta_wet is None else delta_wet
        f = derived.f if f is None else f
        source = f"material {material}"
    elif any(v is not None for v in (packing_radius_um, h_um_s, F_fr, monolayers)):
        raise ParameterError("packing_radius_um, h_um_s, F_fr and monolayers (--packing-radius-um, --h-um-s, "
                             "--F-fr, --monolayers) need a material (--material) or a protocol (--protocol).")
    missing = [n for n, v in (("S", S), ("Bi", Bi), ("delta_wet", delta_wet), ("f", f)) if v is None]
    flags = {"S": "--S", "Bi": "--Bi", "delta_wet": "--delta-wet", "f": "--f"}
    if missing:
        raise ParameterError(
            f"missing {', '.join(missing)} ({', '.join(flags[n] for n in missing)}): give all four state variables, "
            "a protocol (--protocol), or a material (--material) with packing_radius_um and h_um_s."
        )
    point = criteria.predict(S, Bi, delta_wet, f)
    mc_res = solve_res = None
    if resolved is not None:
        from labkit import uncertainty

        n_mc = resolved.samples if mc is None else mc
        if n_mc:
            mc_res = uncertainty.predict_mc(resolved, n=n_mc)
        if target is not None:
            lo, hi = solve_range if solve_range else (None, None)
            solve_res = uncertainty.solve_for(resolved, target, solve, lo=lo, hi=hi)
        by_h = resolved.regime_by_monolayers()
        if len(set(by_h.values())) > 1:
            notes.append("the regime depends on the number of monolayers H (f = sqrt(M) F_fr / H): "
                         + ", ".join(f"H = {h:g}: {r}" for h, r in by_h.items()))
    inputs = derived.to_dict() if derived is not None else None
    provenance = list(resolved.provenance) if resolved is not None else []
    return Prediction(point, inputs, source, mc_res, solve_res, tuple(notes), files, tuple(provenance))


def check_plot_path(path) -> Path:
    """A figure path must end in .png, .pdf or .svg (so no other file, e.g. an image stack, is replaced)."""
    from labkit.errors import ParameterError

    path = Path(path)
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise ParameterError(f"a plot file must end in .png, .pdf or .svg, got {path.name!r}; rename it.")
    if path.is_dir():
        raise ParameterError(f"the plot path {str(path)!r} is a folder; give a file name ending in .png.")
    from labkit._atomic import check_writable

    check_writable(path.parent)                                      # before any computation
    return path


def _load(protocol):
    if isinstance(protocol, str | Path):
        from labkit.protocol import load_protocol

        return load_protocol(protocol), (protocol,)
    return protocol, ()
