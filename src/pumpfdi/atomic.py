"""Atomic output files: written beside the target, renamed over it only on success.

Every file pumpfdi writes (Runs, converted logs, libraries, reports) goes through
:func:`atomic_output`: the writer fills a temporary file in the target's folder, which is
renamed over the target (``os.replace``, atomic on POSIX within one file system) only when
the writer finished without error. A failure - a full disk, an exception in the writer, a
Ctrl-C - removes the temporary file and leaves the previous target untouched, so a reader
never sees a truncated file and a good old result is never lost to a failed new one.
Operating-system failures become one :class:`~pumpfdi.errors.OutputError` line naming the
file and the reason (``No space left on device``).
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from collections.abc import Iterator
from os import PathLike
from pathlib import Path

from pumpfdi.errors import OutputError

#: errno values that mean "this output cannot be written here" (reported in one line).
_OUTPUT_ERRNOS = frozenset(
    {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM, errno.EFBIG,
     errno.ENOENT, errno.ENOTDIR, errno.EISDIR, errno.ENAMETOOLONG}
)  # fmt: skip


def output_error(path: str | PathLike[str], exc: OSError) -> OutputError:
    """The one-line error for an OS failure writing ``path``.

    Examples
    --------
    >>> str(output_error("run.parquet", OSError(28, "No space left on device")))
    'run.parquet: cannot write (No space left on device)'
    """
    reason = exc.strerror or str(exc) or type(exc).__name__
    return OutputError(f"{path}: cannot write ({reason})")


@contextlib.contextmanager
def atomic_output(path: str | PathLike[str], *, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it over ``path`` when the block succeeds.

    Parameters
    ----------
    path : str or path
        The target file. Its folder must exist (it is not created: a typo in a folder name
        should fail, not scatter outputs).
    suffix : str or None
        Suffix of the temporary file (default the target's, so writers that look at the
        suffix - pyarrow, python-can - pick the right format).

    Yields
    ------
    pathlib.Path
        The temporary file to write (already created, empty).

    Raises
    ------
    OutputError
        The folder is missing or not writable, the disk is full, or the rename fails; the
        previous ``path`` is kept.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_output(d / "a.txt") as tmp:
    ...     _ = tmp.write_text("new")
    >>> (d / "a.txt").read_text(), sorted(p.name for p in d.iterdir())
    ('new', ['a.txt'])
    """
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise OutputError(f"{target}: cannot write (folder {folder} does not exist)")
    sfx = target.suffix if suffix is None else suffix
    try:
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=f".tmp{sfx}", dir=folder)
    except OSError as exc:
        raise output_error(target, exc) from exc
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        if exc.errno in _OUTPUT_ERRNOS or isinstance(exc, PermissionError):
            raise output_error(target, exc) from exc
        raise
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
