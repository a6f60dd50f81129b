"""Which axis of a stack is time: the rules of :mod:`labkit.io` for T, Z, C, S, Y, X.

The axes are tifffile's letters (``series.axes``): T time, Z depth, C channel,
S colour samples, Y rows, X columns; I and Q are the unnamed sequence of pages of
a plain multi-page TIFF. The rules (documented in :mod:`labkit.io`):

1. A file has at most one time axis (T, I or Q of size > 1).
2. ``z=`` picks a plane of Z and ``channel=`` a channel of C (or a colour sample of
   S when there is no C). A Z or C of size > 1 left unpicked beside a time axis is
   an error naming the flag: the planes are never read as time points.
3. Without a time axis, the one axis of size > 1 left unpicked (Z of a plain Fiji
   stack, C of a tifffile ImageJ stack written without axes) is read as time, with
   a note; two such axes are an error.
4. Any other axis of size > 1 (positions, angles, ...) is an error.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field

from labkit.errors import InputFileError, ParameterError

TIME_LIKE = "TIQ"
_NAMES = {"Z": "Z planes", "C": "channels", "T": "time points", "I": "pages", "Q": "pages", "S": "colour samples"}


@dataclass
class AxisPlan:
    """How to take 2-D frames out of an array with ``axes``.

    ``time`` is the time axis letter (None: one frame); ``fixed`` maps other axes
    to the index read; ``sample`` is the colour sample picked (None: luminance when
    ``"S"`` remains in the frame).
    """

    axes: str
    shape: tuple
    time: str | None
    fixed: dict
    sample: int | None
    notes: list = field(default_factory=list)

    @property
    def n_frames(self) -> int:
        return 1 if self.time is None else int(self.shape[self.axes.index(self.time)])

    def index(self, t: int) -> dict:
        """The index of every non-spatial axis for frame ``t``."""
        idx = {a: 0 for a in self.axes if a not in "YXS"}
        idx.update(self.fixed)
        if self.time is not None:
            idx[self.time] = t
        return idx


def _check_index(name: str, flag: str, v, n: int, what: str, source: str) -> int:
    if isinstance(v, bool) or not isinstance(v, numbers.Integral):
        raise ParameterError(f"{name} must be an integer index 0..{n - 1} ({flag}), got {v!r}.")
    if not 0 <= v < n:
        raise ParameterError(f"{name} ({flag}) must be in 0..{n - 1}: {source} has {n} {what}, got {v}.")
    return int(v)


def plan_axes(axes: str, shape, *, channel, z, source: str) -> AxisPlan:
    """Apply the rules of this module; ``channel`` is None, ``"grey"`` or an int."""
    axes = str(axes)
    shape = tuple(int(s) for s in shape)
    sizes = dict(zip(axes, shape, strict=True))
    if "Y" not in axes or "X" not in axes:
        raise InputFileError(f"{source}: axes {axes!r} (shape {shape}) have no Y and X; expected an image stack.")
    big = [a for a, s in zip(axes, shape, strict=True) if s > 1 and a not in "YX"]
    if len(set(big)) != len(big):
        raise InputFileError(f"{source}: axes {axes!r} of shape {shape} do not say which is time, Z or channel; "
                             "save it as an ImageJ hyperstack (axes TZCYX) or an OME-TIFF.")
    notes = []
    fixed = {}
    sample = None
    # z=
    nz = sizes.get("Z", 1)
    if z is not None:
        fixed["Z"] = _check_index("z", "--z", z, nz, "Z planes", source)
    # channel=
    nc, ns = sizes.get("C", 1), sizes.get("S", 1)
    if channel == "grey":
        if nc > 1:
            raise ParameterError(f"channel 'grey' (--channel grey) is the luminance of a colour image, but {source} "
                                 f"has {nc} separate channels (C): give channel= (--channel) an index 0..{nc - 1}.")
    elif channel is not None:
        if nc > 1:
            fixed["C"] = _check_index("channel", "--channel", channel, nc, "channels", source)
        elif ns > 1:
            sample = _check_index("channel", "--channel", channel, ns, "colour samples", source)
        else:
            _check_index("channel", "--channel", channel, 1, "channel (grey frames)", source)
    if ns not in (1, 3, 4):
        raise InputFileError(f"{source}: {ns} samples per pixel (axes {axes!r}); expected grey, RGB or RGBA.")
    for a in big:
        if a not in TIME_LIKE + "ZCS":
            raise InputFileError(f"{source}: axis {a!r} of size {sizes[a]} (axes {axes!r}) is not supported; "
                                 "split the file into one time-lapse per position or angle first.")
    timelike = [a for a in big if a in TIME_LIKE]
    if len(timelike) > 1:
        raise InputFileError(f"{source}: axes {axes!r} of shape {shape} hold more than one sequence axis "
                             f"({', '.join(timelike)}); save it as an ImageJ hyperstack (axes TZCYX) or an OME-TIFF.")
    left = [a for a in ("Z", "C") if sizes.get(a, 1) > 1 and a not in fixed]
    if timelike:
        time = timelike[0]
        for a in left:
            flag, arg = ("--z", "z") if a == "Z" else ("--channel", "channel")
            raise ParameterError(f"{source} has {sizes[a]} {_NAMES[a]} beside its {sizes[time]} time points "
                                 f"(axes {axes!r}): choose one with {arg}= ({flag} 0..{sizes[a] - 1}); "
                                 f"they are not read as time points.")
    elif len(left) == 1:
        time = left[0]
        flag, arg = ("--z", "z") if time == "Z" else ("--channel", "channel")
        notes.append(f"no time axis (T) in the metadata: the {sizes[time]} {_NAMES[time]} ({time}) are read as "
                     f"{sizes[time]} time points; if they are not, pick one with {arg}= ({flag})")
    elif len(left) > 1:
        raise ParameterError(f"{source} has {sizes['Z']} Z planes and {sizes['C']} channels and no time axis "
                             f"(axes {axes!r}): choose z= (--z 0..{sizes['Z'] - 1}) and channel= "
                             f"(--channel 0..{sizes['C'] - 1}).")
    else:
        time = None
    return AxisPlan(axes, shape, time, fixed, sample, notes)
