"""One writer for every results folder (``reproduce``, ``sweep``, ``compare``).

A results folder is whole or absent:

1. :meth:`ResultsFolder.check` runs **before** any computing: the folder (or
   the nearest existing parent) must be a writable folder, and a non-empty
   folder must hold a ``manifest.json`` of an earlier run (else ``--overwrite``).
2. :meth:`ResultsFolder.write` builds the new folder as a hidden sibling
   (``.NAME.airsusp-PID-XXXX``): every file, then ``manifest.json`` (command,
   version, parameters, engine, date, every file with its SHA-256), and then
   swaps it with the old folder in one atomic rename (``renameat2`` with
   ``RENAME_EXCHANGE`` on Linux; elsewhere two renames, the folder absent for
   an instant in between). The old folder is deleted after the swap.

The files of the previous run (those its manifest lists) are not carried
over, so no stale figure sits next to a new report; files the user put in
the folder are carried over (hard links, no copy). Killed at any moment
(SIGTERM, SIGKILL), the folder holds the old run or the new one, never a mix;
a hidden sibling left by a killed process is removed by the next writer. Two
processes writing the same folder at once each swap in a whole run. Files
get the user's umask (``0644`` under ``umask 022``).
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from airsusp._version import __version__
from airsusp.errors import ParameterError

__all__ = ["MANIFEST", "ResultsFolder", "check_output_file", "check_parent_writable",
           "current_umask", "file_mode", "sha256_of"]

MANIFEST = "manifest.json"
_TAG = ".airsusp-"


def current_umask() -> int:
    """The process's umask (read without changing it, where the OS allows)."""
    try:
        with open("/proc/self/status", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def file_mode(directory: bool = False) -> int:
    """Permission bits a new file (or folder) gets under the user's umask."""
    return (0o777 if directory else 0o666) & ~current_umask()


def sha256_of(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _read_manifest(folder: Path) -> dict[str, Any] | None:
    try:
        data = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or not isinstance(data.get("files"), dict):
        return None
    return data


def _exchange(first: Path, second: Path) -> bool:
    """Swap two paths atomically (Linux ``renameat2(RENAME_EXCHANGE)``); False if unsupported."""
    name = ctypes.util.find_library("c")
    if not name:
        return False
    try:
        libc = ctypes.CDLL(name, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    result = renameat2(at_fdcwd, os.fsencode(first), at_fdcwd, os.fsencode(second),
                       rename_exchange)
    if result == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), str(first))


def is_run_store(path: Path) -> bool:
    """Whether ``path`` is a run store of the dask engine (:mod:`airsusp.engine.store`)."""
    try:
        meta = json.loads((path / "zarr.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(meta, dict) and "airsusp_store" in meta.get("attributes", {})


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def check_parent_writable(option: str, path: str | Path, what: str = "file") -> None:
    """Refuse a path whose folder cannot be made or written (before any computing).

    Parameters
    ----------
    option : str
        The option that gave the path (``out``, ``plot``).
    path : str or Path
        A file or folder to be written.
    what : str
        ``"file"`` or ``"folder"``, for the message.
    """
    path = Path(path)
    ancestor = path.absolute().parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ParameterError(option, str(path),
                             f"a {what} whose folder can be made ({ancestor} is a file)")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise ParameterError(option, str(path), f"a writable place ({ancestor} is read-only)")


def check_output_file(option: str, path: str | Path | None) -> None:
    """Refuse, before computing, an output file that cannot be written (None: no file).

    Parameters
    ----------
    option : str
        The option that gave the path (``out``, ``plot``).
    path : str or Path or None
        The file to be written.
    """
    if path is None:
        return
    if Path(path).is_dir():
        raise ParameterError(option, str(path), "a file name (this is a folder)")
    if Path(path).exists() and not os.access(path, os.W_OK):
        raise ParameterError(option, str(path), "a writable file (this one is read-only)")
    check_parent_writable(option, path)


class ResultsFolder:
    """A results folder written whole or not at all.

    Parameters
    ----------
    path : Path
        The folder (``--out``).
    overwrite : bool
        Write into a non-empty folder that has no ``manifest.json``
        (``--overwrite``); its files of the same names are replaced, the
        others kept.
    option : str
        The option that named the folder, for error messages.
    """

    def __init__(self, path: str | Path, overwrite: bool = False, option: str = "out") -> None:
        self.path = Path(path)
        self.overwrite = bool(overwrite)
        self.option = option

    # -- before computing -------------------------------------------------------------
    def check(self) -> None:
        """Refuse, before any work, a folder that cannot be written or must not be.

        Raises
        ------
        ParameterError
            The path is a file; a parent is a file; the folder (or the parent
            it would be made in) is not writable; or the folder is non-empty,
            has no manifest and ``overwrite`` is false.
        """
        path = self.path
        if path.exists() and not path.is_dir():
            raise ParameterError(self.option, str(path), "a folder (this is a file)")
        check_parent_writable(self.option, path, "folder")
        if path.is_dir():
            if not os.access(path, os.R_OK | os.X_OK):
                raise ParameterError(self.option, str(path), "a readable folder")
            # A run store (--store, default OUT/store.zarr) is airsusp's own:
            # a resumed run finds it in a folder that has no manifest yet.
            entries = [e for e in path.iterdir() if not is_run_store(e)]
            if entries and _read_manifest(path) is None and not self.overwrite:
                raise ParameterError(self.option, str(path),
                                     f"an empty folder or one written by airsusp (with "
                                     f"{MANIFEST}); this one holds {len(entries)} other "
                                     "files: choose another --out or add --overwrite")

    # -- writing ----------------------------------------------------------------------
    def _sweep_leftovers(self) -> None:
        """Remove hidden siblings left by killed writers (their process is gone)."""
        parent = self.path.parent
        prefix = f".{self.path.name}{_TAG}"
        with contextlib.suppress(OSError):
            for entry in parent.iterdir():
                if not entry.name.startswith(prefix):
                    continue
                try:
                    pid = int(entry.name[len(prefix):].split("-")[0])
                except ValueError:
                    continue
                if pid != os.getpid() and not _pid_alive(pid):
                    shutil.rmtree(entry, ignore_errors=True)

    def _carry_over(self, staging: Path, new_names: set[str]) -> None:
        """Hard-link into ``staging`` the old folder's files that are not a run's output."""
        old = self.path
        if not old.is_dir():
            return
        manifest = _read_manifest(old)
        listed = set(manifest["files"]) if manifest else set()
        for entry in old.iterdir():
            name = entry.name
            if name in new_names or name in listed or name == MANIFEST:
                continue
            target = staging / name
            if entry.is_dir() and not entry.is_symlink():
                shutil.copytree(entry, target, symlinks=True, copy_function=_link_or_copy)
            else:
                _link_or_copy(entry, target)

    def write(self, writers: Mapping[str, Callable[[Path], None]],
              info: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """Write every file and the manifest into a sibling, then swap it into place.

        Parameters
        ----------
        writers : mapping of str to callable
            File name (no folders) to ``write(path)``, which writes that file.
        info : mapping, optional
            Manifest entries: ``command``, ``parameters``, ``engine`` and any
            others (JSON-ready).

        Returns
        -------
        dict
            The manifest written.
        """
        self.check()
        parent = self.path.parent
        parent.mkdir(parents=True, exist_ok=True)
        self._sweep_leftovers()
        staging = Path(tempfile.mkdtemp(dir=parent,
                                        prefix=f".{self.path.name}{_TAG}{os.getpid()}-"))
        try:
            os.chmod(staging, file_mode(directory=True))
            files: dict[str, dict[str, Any]] = {}
            for name, write in writers.items():
                if Path(name).name != name or name in ("", ".", "..", MANIFEST):
                    raise ValueError(f"not a plain file name: {name!r}")
                target = staging / name
                write(target)
                os.chmod(target, file_mode())
                files[name] = {"sha256": sha256_of(target), "bytes": target.stat().st_size}
            manifest = {"command": None, "version": __version__, "parameters": None,
                        "engine": None, **dict(info or {}),
                        "date": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
                        "files": files}
            text = json.dumps(manifest, indent=1, sort_keys=False, default=str) + "\n"
            (staging / MANIFEST).write_text(text, encoding="utf-8")
            os.chmod(staging / MANIFEST, file_mode())
            self._carry_over(staging, set(files))
            self._swap_in(staging)
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise
        return manifest

    def _swap_in(self, staging: Path) -> None:
        if not self.path.exists():
            try:
                os.rename(staging, self.path)
                return
            except OSError as error:
                if error.errno not in (errno.EEXIST, errno.ENOTEMPTY):
                    raise   # another writer made it meanwhile: swap with theirs
        if _exchange(staging, self.path):
            shutil.rmtree(staging, ignore_errors=True)   # staging now holds the old run
            return
        retired = Path(tempfile.mkdtemp(dir=self.path.parent,
                                        prefix=f".{self.path.name}{_TAG}{os.getpid()}-old-"))
        os.rmdir(retired)
        os.rename(self.path, retired)
        os.rename(staging, self.path)
        shutil.rmtree(retired, ignore_errors=True)


def _link_or_copy(source: str | Path, target: str | Path) -> None:
    try:
        os.link(source, target, follow_symlinks=False)
    except OSError:
        shutil.copy2(source, target, follow_symlinks=False)
