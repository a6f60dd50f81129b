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


def check_output_folder(out: str | os.PathLike, *, overwrite: bool = False, inputs: tuple = ()) -> Path:
    """Refuse an output folder that cannot be written as a whole, before any computation.

    The folder must not hold an input (it is replaced as a whole), must not be a
    file, must be empty or absent unless ``overwrite``, and its parent must be
    writable. Returns the folder as a Path.
    """
    from labkit.errors import ParameterError

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"the output folder {str(out)!r} is a file; give a folder path with -o.")
    res = out.resolve()
    for src in inputs:
        if src is None:
            continue
        s = Path(src).resolve()
        if s == res or res in s.parents:
            raise ParameterError(f"the output folder {str(out)!r} holds the input {str(src)!r}; choose an output "
                                 "folder outside the input's folder.")
    if out.is_dir() and any(out.iterdir()):
        if not overwrite:
            raise ParameterError(f"{out}/ is not empty: choose another output folder, or pass --overwrite "
                                 "(overwrite=True) to replace an earlier labkit output there as a whole.")
        if not written_by_labkit(out):
            # the folder is replaced as a whole: a folder of the user's own files would be deleted with it
            names = sorted(p.name for p in out.iterdir())
            raise ParameterError(f"{out}/ holds files labkit did not write ({', '.join(names[:3])}"
                                 f"{', ...' if len(names) > 3 else ''}), and --overwrite replaces the folder as a "
                                 "whole: choose another output folder, or empty this one yourself.")
    check_writable(res.parent)                                       # the temporary sibling is made there
    return out


MARKER = ".labkit-output"   # written into every output folder that atomic_folder makes


def written_by_labkit(folder: str | os.PathLike) -> bool:
    """True where ``folder`` is an output folder labkit wrote, which ``--overwrite`` may replace.

    Such a folder holds the marker file ``.labkit-output`` (written by :func:`atomic_folder`
    since 2026-12-23) or, written before the marker, a top-level JSON file naming a
    ``labkit_version`` (every command's summary or provenance).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     _ = (Path(d) / "notes.txt").write_text("mine")
    ...     before = written_by_labkit(d)
    ...     _ = (Path(d) / MARKER).write_text("labkit")
    ...     before, written_by_labkit(d)
    (False, True)
    """
    folder = Path(folder)
    if (folder / MARKER).is_file():
        return True
    for p in folder.glob("*.json"):
        try:
            if '"labkit_version"' in p.read_text(encoding="utf-8", errors="replace")[:200_000]:
                return True
        except OSError:
            continue
    return False


def check_writable(path: str | os.PathLike) -> None:
    """Refuse, before any computation, an output path whose nearest existing parent cannot be written.

    A folder that exists is itself checked (a sweep writes into it); otherwise its
    nearest existing ancestor, where it would be created.

    Parameters
    ----------
    path : str or path-like
        The output file or folder (it need not exist).

    Raises
    ------
    InputFileError
        If that folder cannot be written.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     check_writable(Path(d) / "new" / "plot.png")
    """
    from labkit.errors import InputFileError

    p = Path(path).resolve()
    parent = p if p.is_dir() else p.parent
    while not parent.exists():
        parent = parent.parent
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputFileError(f"cannot write into {str(parent)!r} (permission denied); choose another output folder.")


_INTERRUPTED = [False]   # set by the CLI's SIGINT handler (labkit.cli): a Ctrl-C that arrived


def note_interrupt() -> None:
    """Record a Ctrl-C, so that :func:`raise_if_interrupted` can act on it later.

    The CLI's SIGINT handler calls it before raising KeyboardInterrupt: that exception is lost
    when the signal lands in a C callback (llvmlite's object-cache callback while numba
    compiles on a first run prints "Exception ignored" and goes on), and the command would
    then finish and write its outputs after Ctrl-C.

    Examples
    --------
    >>> note_interrupt(); _INTERRUPTED[0]
    True
    >>> _INTERRUPTED[0] = False
    """
    _INTERRUPTED[0] = True


def raise_if_interrupted() -> None:
    """Raise KeyboardInterrupt if a Ctrl-C was recorded (:func:`note_interrupt`); else nothing.

    Examples
    --------
    >>> raise_if_interrupted()            # no Ctrl-C recorded
    """
    if _INTERRUPTED[0]:
        raise KeyboardInterrupt


@contextlib.contextmanager
def atomic_folder(out: str | os.PathLike, *, overwrite: bool = False, inputs: tuple = ()):
    """Yield a temporary sibling folder; on success it replaces ``out`` as a whole, else it is removed.

    An interrupted or failed write (Ctrl-C, a full disk, an exception) leaves the
    earlier ``out`` intact, or no ``out`` at all: never a mix of old and new files.
    """
    import shutil

    out = check_output_folder(out, overwrite=overwrite, inputs=inputs)
    parent = out.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=parent))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)
    try:
        yield tmp
        from labkit import __version__

        (tmp / MARKER).write_text(f"written by labkit {__version__}; `--overwrite` may replace this folder as a "
                                  "whole\n", encoding="utf-8")
        raise_if_interrupted()          # a Ctrl-C that was swallowed on the way: keep the earlier out
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=parent))
            os.replace(out, old / "x")
            os.replace(tmp, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def folder_lock(folder: str | os.PathLike, name: str, what: str):
    """Take the exclusive lock file ``folder/name`` without waiting; close the returned file to release it.

    Parameters
    ----------
    folder : str or path-like
        The output folder, which must exist.
    name : str
        The lock file's name in ``folder`` (e.g. ``".batch.lock"``).
    what : str
        What writes to the folder, for the message (e.g. ``"batch"``).

    Returns
    -------
    file object
        The open lock file; the lock is held until it is closed.

    Raises
    ------
    ParameterError
        If another process holds the lock.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     fh = folder_lock(d, ".batch.lock", "batch")
    ...     fh.close()
    """
    import fcntl

    from labkit.errors import ParameterError

    fh = open(Path(folder) / name, "w")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        raise ParameterError(f"another labkit {what} is writing to {folder}; wait for it or use another -o "
                             "folder.") from None
    return fh
