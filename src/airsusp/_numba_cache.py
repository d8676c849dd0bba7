"""Where numba keeps airsusp's compiled kernels, and a cache that heals itself.

numba's ``cache=True`` checks only the source file of the function it
compiled: a kernel that inlines a physics function from another file would
be loaded stale after that file changed (an upgrade, or an edit). The cache
therefore lives in a folder named after a hash of every source file of the
package, so any change anywhere starts a fresh cache. The base folder is
``$NUMBA_CACHE_DIR`` if set, else ``~/.cache/airsusp`` (or the system's
temporary folder if neither exists nor can be made).

Two faults of numba's own cache are handled here, for airsusp's kernels only:

* A corrupt entry (a truncated file: ``EOFError``; random bytes:
  ``UnpicklingError``) is reported in one line on stderr, deleted (or
  bypassed when the folder is read-only) and the kernel recompiled; the run
  succeeds.
* A read-only folder holding a pre-built cache (a shared installation, a
  container image) is used as it is: numba's locator refuses any folder it
  cannot write to; airsusp's accepts a readable one, and a kernel that is not
  in it is compiled in memory without trying to save it.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import sys
import tempfile
from pathlib import Path

import numba
from numba.core import caching

__all__ = ["cache_directory"]

_PACKAGE = Path(__file__).resolve().parent

#: What a damaged cache file raises when numba unpickles it.
_CORRUPT = (EOFError, ValueError, TypeError, AttributeError, ImportError, IndexError,
            KeyError, MemoryError, OverflowError, pickle.UnpicklingError)

_notices: set[str] = set()


def _notice(kind: str, text: str) -> None:
    """One line on stderr, once per kind and process."""
    if kind not in _notices:
        _notices.add(kind)
        print(f"airsusp: {text}", file=sys.stderr)


def _source_hash(package: Path) -> str:
    digest = hashlib.sha1()
    for path in sorted(package.rglob("*.py")):
        digest.update(str(path.relative_to(package)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _readable_folder(folder: Path) -> bool:
    return folder.is_dir() and os.access(folder, os.R_OK | os.X_OK)


def cache_directory() -> Path:
    """The numba cache folder for this exact version of the package's sources.

    A folder that exists and can be read is used even if it cannot be written
    (a pre-built, read-only cache); one that does not exist is made, else a
    folder under the system's temporary folder is used.
    """
    base = os.environ.get("NUMBA_CACHE_DIR") or str(Path.home() / ".cache" / "airsusp")
    folder = Path(base) / f"airsusp-{_source_hash(_PACKAGE)}"
    if _readable_folder(folder):
        return folder
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        folder = Path(tempfile.gettempdir()) / "airsusp-numba" / folder.name
        folder.mkdir(parents=True, exist_ok=True)
    return folder


def _discard(path: str, error: BaseException) -> None:
    """Delete a corrupt cache file (or leave it, in a read-only folder), with a notice."""
    try:
        os.unlink(path)
        action = "deleted"
    except OSError:
        action = "bypassed (read-only)"
    _notice("corrupt", f"compiled-kernel cache file {Path(path).name} is corrupt "
                       f"({type(error).__name__}): {action}, recompiling")


class _HealingCacheFile(caching.IndexDataCacheFile):
    """numba's index/data cache file, tolerant of corrupt files and read-only folders."""

    def _load_index(self):
        try:
            return super()._load_index()
        except _CORRUPT as error:
            _discard(self._index_path, error)
            return {}
        except OSError:
            return {}

    def _load_data(self, name):
        try:
            return super()._load_data(name)
        except _CORRUPT as error:
            _discard(self._data_path(name), error)
            raise OSError("corrupt cache data") from error  # numba's load() -> a miss

    def save(self, key, data):
        try:
            super().save(key, data)
        except OSError as error:
            _notice("save", f"cannot save compiled kernels in {self._cache_path} "
                            f"({error.strerror or error}): compiled for this run only")


class _AirsuspLocator(caching.UserProvidedCacheLocator):
    """The cache folder for airsusp's kernels: usable when readable, even if read-only."""

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            Path(py_file).resolve().relative_to(_PACKAGE)
        except (ValueError, OSError):
            return None
        if not numba.config.CACHE_DIR:
            return None
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError:
            return None
        return self

    def ensure_cache_path(self):
        """Make the folder (if it can be made); a readable, read-only one is accepted."""
        try:
            super().ensure_cache_path()
        except OSError:
            if not _readable_folder(Path(self.get_cache_path())):
                raise


caching.IndexDataCacheFile = _HealingCacheFile
if _AirsuspLocator not in caching.CacheImpl._locator_classes:
    caching.CacheImpl._locator_classes.insert(0, _AirsuspLocator)

numba.config.CACHE_DIR = str(cache_directory())
