"""The one place that finds the top-level data folders ``faults/`` and ``signatures/``, and
the user's cache folder (:func:`cache_dir`).

Search order (STYLE.md section 1: never the working directory):

1. a path the user passes (``--faults DIR``, ``load_faults(DIR)``): used as given, and an error
   if it is not a folder;
2. a development install (editable, or running from a clone): the folder beside ``src/`` in
   the source tree, i.e. ``<repo>/faults`` for ``<repo>/src/pumpfdi/resources.py``, recognised
   by the ``pyproject.toml`` next to ``src/``;
3. an installed wheel: package data ``pumpfdi/_data/<name>``, which the build copies from the
   top-level folder (pyproject ``[tool.setuptools.package-data]`` + ``package-dir``).

``importlib.resources`` gives the package-data location (it also works from a zip).
"""

from __future__ import annotations

from importlib.resources import files
from importlib.resources.abc import Traversable
from os import PathLike, fspath
from pathlib import Path
from typing import Final, Literal

from pumpfdi.errors import ConfigError

Folder = Literal["faults", "signatures"]
FOLDERS: Final[tuple[str, ...]] = ("faults", "signatures")
_HERE: Final = Path(__file__).resolve()


def source_tree_dir(name: Folder) -> Path | None:
    """The folder ``name`` beside ``src/`` when pumpfdi runs from a source tree.

    Parameters
    ----------
    name : {"faults", "signatures"}
        Which folder.

    Returns
    -------
    Path or None
        ``<repo>/<name>``, or ``None`` outside a source tree or when the folder is absent.
    """
    src = _HERE.parents[1]
    repo = src.parent
    if src.name != "src" or not (repo / "pyproject.toml").is_file():
        return None
    path = repo / name
    return path if path.is_dir() else None


def package_data_dir(name: Folder) -> Traversable | None:
    """The folder ``name`` shipped as package data in an installed wheel.

    Parameters
    ----------
    name : {"faults", "signatures"}
        Which folder.

    Returns
    -------
    Traversable or None
        ``pumpfdi/_data/<name>``, or ``None`` when the install does not hold it.
    """
    try:
        path = files("pumpfdi").joinpath("_data", name)
    except (ModuleNotFoundError, FileNotFoundError):  # pragma: no cover - odd installs
        return None
    return path if path.is_dir() else None


def data_dir(name: Folder, path: str | PathLike[str] | None = None) -> Path | Traversable:
    """Locate a top-level data folder: the given path, the source tree, or package data.

    Parameters
    ----------
    name : {"faults", "signatures"}
        Which folder.
    path : path or None
        A folder the user chose; when given it is the only candidate.

    Returns
    -------
    Path or Traversable
        The folder (a ``Path`` except for a zipped install).

    Raises
    ------
    ConfigError
        ``name`` is not a known folder, ``path`` is not a folder, or no copy is found.

    Examples
    --------
    >>> data_dir("faults").joinpath("piston_bore_wear.toml").is_file()
    True
    """
    if name not in FOLDERS:
        raise ConfigError(f"data folder {name!r}: unknown (known: {', '.join(FOLDERS)})")
    if path is not None:
        chosen = Path(fspath(path))
        if not chosen.is_dir():
            raise ConfigError(f"{chosen}: not a folder (given as the {name} folder)")
        return chosen
    found = source_tree_dir(name)
    if found is not None:
        return found
    shipped = package_data_dir(name)
    if shipped is not None:
        return shipped
    raise ConfigError(
        f"{name}: no {name}/ folder found beside the source tree nor in the installed package "
        f"data (pass the folder explicitly)"
    )


def faults_dir(path: str | PathLike[str] | None = None) -> Path | Traversable:
    """The fault-definition folder (``faults/``); see :func:`data_dir`.

    Parameters
    ----------
    path : path or None
        A folder the user chose.

    Returns
    -------
    Path or Traversable
        The folder.
    """
    return data_dir("faults", path)


def signatures_dir(path: str | PathLike[str] | None = None) -> Path | Traversable:
    """The signature-library folder (``signatures/``); see :func:`data_dir`.

    Parameters
    ----------
    path : path or None
        A folder the user chose.

    Returns
    -------
    Path or Traversable
        The folder.
    """
    return data_dir("signatures", path)


def cache_dir() -> Path:
    """The folder of pumpfdi's own caches (the fitted diagnoser, the source digest).

    Returns
    -------
    Path
        ``$PUMPFDI_CACHE_DIR``, else ``~/.cache/pumpfdi`` (not created here).
    """
    import os

    return Path(os.environ.get("PUMPFDI_CACHE_DIR") or Path.home() / ".cache" / "pumpfdi")
