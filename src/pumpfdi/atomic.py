"""Atomic output files: written beside the target, renamed over it only on success.

Every file pumpfdi writes (Runs, converted logs, libraries, reports) goes through
:func:`atomic_output`: the writer fills a temporary file in the target's folder, which is
renamed over the target (``os.replace``, atomic on POSIX within one file system) only when
the writer finished without error. A failure - a full disk, an exception in the writer, a
Ctrl-C - removes the temporary file and leaves the previous target untouched, so a reader
never sees a truncated file and a good old result is never lost to a failed new one.
Operating-system failures become one :class:`~pumpfdi.errors.OutputError` line naming the
file and the reason (``No space left on device``); a writer's own one-line
:class:`~pumpfdi.errors.PumpfdiError` that names the temporary file is re-raised naming the
target, so the user reads the name they gave.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
import stat
from collections.abc import Iterator
from os import PathLike
from pathlib import Path

from pumpfdi.errors import OutputError, PumpfdiError

#: errno values that mean "this output cannot be written here" (reported in one line).
_OUTPUT_ERRNOS = frozenset(
    {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM, errno.EFBIG,
     errno.ENOENT, errno.ENOTDIR, errno.EISDIR, errno.ENAMETOOLONG, errno.EIO, errno.EBUSY,
     errno.ETXTBSY}
)  # fmt: skip


def output_error(path: str | PathLike[str], exc: OSError) -> OutputError:
    """The one-line error for an OS failure writing ``path``.

    Examples
    --------
    >>> str(output_error("run.parquet", OSError(28, "No space left on device")))
    'run.parquet: cannot write (No space left on device)'
    """
    code = _errno(exc)  # pyarrow puts it in the text only: "... Detail: [errno 28] ..."
    reason = os.strerror(code) if code else (exc.strerror or str(exc) or type(exc).__name__)
    return OutputError(f"{path}: cannot write ({reason})")


def _errno(exc: OSError) -> int | None:
    if exc.errno is not None:
        return int(exc.errno)
    found = re.search(r"\[errno (\d+)\]", str(exc))  # pyarrow's wording
    return int(found[1]) if found else None


def _create_beside(target: Path, folder: Path, sfx: str) -> Path:
    """Create an empty temporary file in ``folder`` with the permissions the target gets.

    ``tempfile.mkstemp`` would make it owner-only (0600) and the rename would carry that over
    to the output; here a new output gets the usual ``0666 & ~umask`` (the kernel applies the
    umask to ``os.open``'s mode) and a replaced output keeps its own mode.
    """
    try:
        mode = stat.S_IMODE(target.stat().st_mode)
    except OSError:
        mode = None
    for _ in range(100):
        name = folder / f".{target.name}.{secrets.token_hex(4)}.tmp{sfx}"
        try:
            fd = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        except OSError as exc:
            raise output_error(target, exc) from exc
        try:
            if mode is not None:
                os.fchmod(fd, mode)
        finally:
            os.close(fd)
        return name
    raise OutputError(f"{target}: cannot write (no free temporary name in {folder})")


def _sync(path: Path) -> None:
    """Flush a file (or a folder's entries) to the disk, so a crash leaves old or new data."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. a folder that cannot be opened on this system
        return
    try:
        os.fsync(fd)
    except OSError as exc:
        if exc.errno not in (errno.EINVAL, errno.EBADF):  # not supported by this file system
            raise
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_output(
    path: str | PathLike[str], *, suffix: str | None = None, durable: bool = True
) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it over ``path`` when the block succeeds.

    Parameters
    ----------
    path : str or path
        The target file. Its folder must exist (it is not created: a typo in a folder name
        should fail, not scatter outputs).
    suffix : str or None
        Suffix of the temporary file (default the target's, so writers that look at the
        suffix - pyarrow, python-can - pick the right format).
    durable : bool
        Flush the file to the disk before the rename (and the folder after), so a power cut
        leaves the old or the new file, never an empty one. ``False`` for files a reader
        checks and can regenerate (signature-library parts: ~16 ms less per file,
        benchmarks/RESULTS.md "Atomic outputs").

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
    tmp = _create_beside(target, folder, sfx)
    try:
        yield tmp
        if durable:
            _sync(tmp)
        os.replace(tmp, target)
        if durable:
            _sync(folder)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        if _errno(exc) in _OUTPUT_ERRNOS or isinstance(exc, PermissionError):
            raise output_error(target, exc) from exc
        raise
    except PumpfdiError as exc:
        tmp.unlink(missing_ok=True)
        text = str(exc)
        if str(tmp) in text or tmp.name in text:
            renamed = text.replace(str(tmp), str(target)).replace(tmp.name, target.name)
            raise type(exc)(renamed) from exc
        raise
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
