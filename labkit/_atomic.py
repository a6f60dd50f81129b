"""Atomic output: write to a temporary file beside the target, then rename (private)."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, *, inputs: tuple = ()):
    """Yield a temporary path; on success rename it to ``path``, else delete it.

    ``inputs`` are paths the caller read: writing over one of them is refused.
    The suffix of ``path`` is kept so that format detection (matplotlib, pandas)
    still works.
    """
    from labkit.errors import InputFileError

    path = Path(path)
    for src in inputs:
        if Path(src).resolve() == path.resolve():
            raise InputFileError(f"refusing to overwrite the input file {str(src)!r}; choose another output path.")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file ordinary permissions
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_text(path: str | os.PathLike, text: str, *, inputs: tuple = ()) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path, inputs=inputs) as tmp:
        tmp.write_text(text, encoding="utf-8")
