"""File output shared by the whole toolkit: atomic writes and the writable-directory check.

A file written through :func:`atomic_path` appears complete or not at all,
with the permissions a plain ``open`` would give. This module sits in
:mod:`platetheory`, the package every other one imports, and uses the
standard library only, so :mod:`fem3d` (VTU files) and :mod:`comparison`
(reports, caches, tables) share one writer.
"""

from collections.abc import Iterator
import contextlib
import os
import tempfile

from .errors import ParameterError

__all__ = ["atomic_path", "atomic_write_text", "writable_directory"]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[str]:
    """Yield a temporary path beside ``path``; on success it replaces ``path``, on error it is removed.

    The file gets the permissions a plain ``open`` would give (``mkstemp``'s
    are owner-only), so a report is readable like any other output.
    """
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{os.path.basename(path)}.", suffix=".tmp")
    os.close(fd)
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically (:func:`atomic_path`).

    Either the complete new file is at ``path`` or, on any error, ``path`` is
    untouched and no temporary file is left behind.
    """
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())


def writable_directory(path: str | os.PathLike, name: str, *, create: bool = True, value: object = None) -> str:
    """``path`` as a string once it is a directory this process can write to, else raise.

    Parameters
    ----------
    path : str or os.PathLike
        The directory.
    name : str
        Name of the parameter in the error (``"--out"``, ``"cache_dir"``...).
    create : bool
        Create ``path`` and its parents if missing; otherwise a missing
        directory is an error and nothing is created.
    value : object, optional
        The value reported in the error (default ``path``), e.g. the file
        path whose directory this is.

    Raises
    ------
    platetheory.errors.ParameterError
        Named ``name``, when the directory cannot be created, is not a
        directory, or is not writable.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     writable_directory(os.path.join(d, "a", "b"), "--out") == os.path.join(d, "a", "b")
    True
    >>> writable_directory(os.devnull, "--out", create=False)
    Traceback (most recent call last):
    ...
    platetheory.errors.ParameterError: --out = '/dev/null' is invalid; valid: a writable directory (not a directory)
    """
    path = os.fspath(path)
    value = path if value is None else value
    valid = "a writable directory"
    if create:
        try:
            os.makedirs(path, exist_ok=True)
        except OSError as exc:
            raise ParameterError(name, value, f"{valid} ({exc.strerror or exc})") from None
    if not os.path.isdir(path):
        why = "not a directory" if os.path.exists(path) else f"no directory {path}"
        raise ParameterError(name, value, f"{valid} ({why})")
    kwargs = {"effective_ids": True} if os.access in os.supports_effective_ids else {}
    if not os.access(path, os.W_OK | os.X_OK, **kwargs):
        raise ParameterError(name, value, f"{valid} ({path} is not writable)")
    return path
