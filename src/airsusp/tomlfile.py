"""Reading a user's TOML file: every way it can be unreadable is a ParameterError.

One reader for ``--config`` files and study files, so a missing file, a
folder, a file without read permission, bytes that are not UTF-8 (a binary
or Latin-1 file) and invalid TOML each give one line naming the option and
the file, never a traceback.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from airsusp.errors import ParameterError

__all__ = ["read_text", "read_toml"]


def read_text(path: str | Path, name: str) -> str:
    """The UTF-8 text of a user file, or a :class:`ParameterError` naming ``name``.

    Parameters
    ----------
    path : str or Path
        The file.
    name : str
        The option or argument that gave it (``config``, ``study``).

    Returns
    -------
    str
    """
    path = Path(path)
    if not path.exists():
        raise ParameterError(name, str(path), "an existing TOML file")
    if not path.is_file():
        raise ParameterError(name, str(path), "a TOML file (this is a folder)")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ParameterError(name, str(path), f"a readable TOML file ({exc.strerror})"
                             ) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(name, str(path), f"a UTF-8 text file (byte {exc.start} is "
                             f"0x{data[exc.start]:02x}: binary, or another encoding such "
                             "as Latin-1)") from None


def read_toml(path: str | Path, name: str) -> dict[str, Any]:
    """The parsed TOML document of a user file, or a :class:`ParameterError` naming ``name``.

    Parameters
    ----------
    path : str or Path
        The file.
    name : str
        The option or argument that gave it (``config``, ``study``).

    Returns
    -------
    dict
    """
    text = read_text(path, name)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(name, str(path), f"valid TOML ({exc})") from None
