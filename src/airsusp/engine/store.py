"""A resumable store of finished runs: one zarr group per chunk, written atomically.

Layout (a zarr v3 hierarchy, readable with ``zarr.open_group``)::

    STORE.zarr/zarr.json               attributes: what is computed (``key``), runs
    STORE.zarr/chunks/c0000000/...     one finished chunk: ``run_index`` and one
                                       array per result field, first axis = run;
                                       attributes: per-run errors, worker, time

A chunk is written into a temporary folder beside ``chunks/`` and renamed
into place: a process killed at any moment leaves either the whole chunk
or none of it (a half-written temporary folder is removed on the next
open). The store's ``key`` names what it holds (the study, the package
version, the run count); a store opened for something else is refused
with the difference named, so a resumed sweep never mixes two studies.
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from airsusp.errors import ParameterError

__all__ = ["ChunkRecord", "RunStore"]

_FORMAT = 1


@dataclass(frozen=True)
class ChunkRecord:
    """One finished chunk read back from a store.

    Attributes
    ----------
    name : str
        Folder name of the chunk (``c0000012``).
    run_index : ndarray of int
        Indices of the runs it holds, in the order of its arrays.
    fields : dict of str to ndarray
        Result arrays, first axis over ``run_index``.
    errors : dict of int to str
        Run index -> why that run failed (its fields are then NaN or 0).
    worker : str
        Address of the worker that computed it.
    elapsed : float
        Time the worker spent on it [s].
    """

    name: str
    run_index: np.ndarray
    fields: dict[str, np.ndarray]
    errors: dict[int, str]
    worker: str
    elapsed: float


def _zarr():
    """The zarr module; :class:`~airsusp.errors.MissingExtraError` without the extra."""
    try:
        import zarr
    except ImportError:
        from airsusp.errors import MissingExtraError

        raise MissingExtraError("store", ["zarr"]) from None
    return zarr


class RunStore:
    """Finished chunks of one study on disk (zarr), for streaming and ``--resume``.

    Parameters
    ----------
    path : str or Path
        Folder of the store (conventionally ``*.zarr``).
    key : mapping
        What the store holds (JSON-serialisable); compared on open.
    resume : bool
        Open an existing store and keep its chunks (its key must match).
        Without it, an existing store at ``path`` is refused, so that a
        finished sweep is not overwritten by accident.
    """

    def __init__(self, path: str | Path, key: Mapping[str, Any], resume: bool = False):
        zarr = _zarr()

        self.path = Path(path)
        self.key = json.loads(json.dumps(dict(key)))
        self._chunks = self.path / "chunks"
        exists = (self.path / "zarr.json").exists()
        if exists and not resume:
            raise ParameterError("store", str(self.path),
                                 "a new folder (this store exists: pass --resume to continue "
                                 "it, or remove it)")
        if exists:
            group = zarr.open_group(str(self.path), mode="r")
            held = dict(group.attrs).get("key")
            if not isinstance(held, dict) or group.attrs.get("airsusp_store") != _FORMAT:
                raise ParameterError("store", str(self.path), "a store written by airsusp")
            self._check_key(held)
        else:
            if self.path.exists() and any(self.path.iterdir()):
                raise ParameterError("store", str(self.path),
                                     "an empty or new folder (it holds other files)")
            group = zarr.open_group(str(self.path), mode="w")
            group.attrs.update({"airsusp_store": _FORMAT, "key": self.key})
        self._chunks.mkdir(parents=True, exist_ok=True)
        for leftover in self.path.glob(".tmp-*"):
            shutil.rmtree(leftover, ignore_errors=True)

    def _check_key(self, held: dict[str, Any]) -> None:
        # In the key's own order: what is computed before how much of it.
        for name in list(self.key) + [k for k in held if k not in self.key]:
            if held.get(name) != self.key.get(name):
                raise ParameterError(
                    "store", str(self.path),
                    f"a store of the same computation (its {name} is {_short(held.get(name))}, "
                    f"this run's is {_short(self.key.get(name))}); use another --store or "
                    "remove it")

    def chunk_names(self) -> list[str]:
        """Names of the finished chunks, in the order they were written."""
        return sorted(p.name for p in self._chunks.iterdir()
                      if p.is_dir() and (p / "zarr.json").exists())

    def done(self) -> np.ndarray:
        """Indices of the runs already in the store (sorted, unique)."""
        zarr = _zarr()

        indices = [np.asarray(zarr.open_array(str(self._chunks / name / "run_index"),
                                              mode="r")[:])
                   for name in self.chunk_names()]
        if not indices:
            return np.zeros(0, dtype=np.int64)
        return np.unique(np.concatenate(indices)).astype(np.int64)

    def write_chunk(self, run_index: np.ndarray, fields: Mapping[str, np.ndarray],
                    errors: Mapping[int, str], worker: str = "", elapsed: float = 0.0) -> str:
        """Write one finished chunk atomically; return its name."""
        zarr = _zarr()

        existing = self.chunk_names()
        number = int(existing[-1][1:]) + 1 if existing else 0
        name = f"c{number:07d}"
        temporary = self.path / f".tmp-{uuid.uuid4().hex}"
        group = zarr.open_group(str(temporary), mode="w")
        index = np.asarray(run_index, dtype=np.int64)
        values, layout = _pack(index.size, fields)
        group.create_array("run_index", data=index)
        group.create_array("values", data=values)
        group.attrs.update({"errors": {str(k): v for k, v in errors.items()},
                            "worker": worker, "elapsed": float(elapsed), "layout": layout})
        _sync_tree(temporary)
        os.replace(temporary, self._chunks / name)
        _sync_directory(self._chunks)
        return name

    def chunks(self) -> Iterator[ChunkRecord]:
        """Every finished chunk, in the order written."""
        zarr = _zarr()

        for name in self.chunk_names():
            group = zarr.open_group(str(self._chunks / name), mode="r")
            attrs = dict(group.attrs)
            fields = _unpack(np.asarray(group["values"][:]), attrs["layout"])
            yield ChunkRecord(name, np.asarray(group["run_index"][:], dtype=np.int64), fields,
                              {int(k): str(v) for k, v in attrs.get("errors", {}).items()},
                              str(attrs.get("worker", "")), float(attrs.get("elapsed", 0.0)))


def _pack(count: int, fields: Mapping[str, np.ndarray]) -> tuple[np.ndarray, list]:
    """Every field as columns of one float64 matrix (lossless), and the layout to undo it.

    One array per chunk instead of one per field: a zarr array costs a
    metadata file and a codec pass, which dominated the write (measured:
    9 arrays 0.18 s per 1000-run chunk, docs/scaling.md). Integers are
    exact in float64 below 2^53; a complex column is its real and imaginary
    parts.
    """
    columns = []
    layout = []
    for name, values in fields.items():
        values = np.asarray(values)
        if values.shape[:1] != (count,):
            raise ValueError(f"field {name!r}: {values.shape[0]} rows for {count} runs")
        if values.dtype.kind == "i" and values.size and np.abs(values).max() >= 2 ** 53:
            raise ValueError(f"field {name!r}: integers beyond float64's exact range")
        flat = values.reshape(count, -1)
        if values.dtype.kind == "c":
            flat = np.hstack([flat.real, flat.imag])
        columns.append(flat.astype(np.float64))
        layout.append([name, values.dtype.str, list(values.shape[1:])])
    matrix = np.hstack(columns) if columns else np.zeros((count, 0))
    return np.ascontiguousarray(matrix), layout


def _unpack(matrix: np.ndarray, layout: list) -> dict[str, np.ndarray]:
    fields = {}
    column = 0
    count = matrix.shape[0]
    for name, dtype, tail in layout:
        dtype = np.dtype(dtype)
        width = int(np.prod(tail, dtype=np.int64)) if tail else 1
        if dtype.kind == "c":
            block = matrix[:, column:column + 2 * width]
            values = np.empty((count, width), dtype=dtype)
            values.real = block[:, :width]  # exact, unlike re + 1j * im (inf, -0)
            values.imag = block[:, width:]
            column += 2 * width
        else:
            values = matrix[:, column:column + width]
            column += width
        fields[name] = values.astype(dtype).reshape((count, *tail))
    return fields


def _short(value: Any) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:28] + "..." + text[-28:]


def _sync_tree(folder: Path) -> None:
    """fsync every file of a folder (so a rename after a crash never exposes empty files)."""
    for path in folder.rglob("*"):
        if path.is_file():
            with open(path, "rb") as handle:
                os.fsync(handle.fileno())


def _sync_directory(folder: Path) -> None:
    try:
        handle = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(handle)
    finally:
        os.close(handle)
