"""Incremental netCDF4 results files that survive a killed run and can be resumed.

xarray cannot append along an existing dimension (MACHINE-NOTES), so the file is written with the
netCDF4 library directly: ``time`` and ``bruise`` are unlimited dimensions, a record is appended
per output sample, and every checkpoint writes the complete simulation state into the
``checkpoint`` group and calls ``sync()``. After a SIGKILL the file holds every record up to the
last sync; :func:`read_checkpoint` gives the state to resume from and the record index to
continue writing at. The root group is an ordinary CF-style dataset that
``xarray.open_dataset`` reads with units (the checkpoint group stays out of the analysis view).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import netCDF4
import numpy as np

from producedem.core.errors import ProducedemError

CHECKPOINT_GROUP = "checkpoint"


class ResultsFileError(ProducedemError):
    """A results file that cannot be written or resumed (the message says why)."""


@dataclass(frozen=True)
class Variable:
    """Declaration of one output variable: dims, dtype, units and a long name."""

    dims: tuple[str, ...]
    units: str
    long_name: str
    dtype: str = "f8"


def _encode_attr(value):
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, int | float | str | np.integer | np.floating):
        return value
    return json.dumps(value, sort_keys=True, default=str)


class ResultsWriter:
    """Writes one run's results incrementally.

    Parameters
    ----------
    path : str or Path
        The ``.nc`` file; created (``mode="w"``) or reopened to resume (``mode="a"``).
    dims : mapping
        Fixed dimension sizes (``fruit``, ``facet``, ...); ``time`` and ``bruise`` are always
        unlimited.
    attrs : mapping
        Global attributes (configuration, versions, seed); non-scalars are stored as JSON text.
    """

    UNLIMITED = ("time", "bruise")

    def __init__(self, path: str | Path, dims: Mapping[str, int] | None = None,
                 attrs: Mapping[str, object] | None = None, mode: str = "w") -> None:
        self.path = Path(path)
        if mode not in ("w", "a"):
            raise ValueError(f"mode must be 'w' or 'a', got {mode!r}")
        try:
            self._ds = netCDF4.Dataset(self.path, mode, format="NETCDF4")
        except OSError as exc:
            raise ResultsFileError(f"cannot open results file {str(self.path)!r}: {exc}") from None
        self._record = 0
        if mode == "w":
            for name in self.UNLIMITED:
                self._ds.createDimension(name, None)
            for name, size in (dims or {}).items():
                self._ds.createDimension(name, int(size))
            self._ds.setncattr("Conventions", "CF-1.10")
            for key, value in (attrs or {}).items():
                self._ds.setncattr(key, _encode_attr(value))
            t = self._ds.createVariable("time", "f8", ("time",))
            t.units = "s"
            t.long_name = "simulated time"
            t.standard_name = "time"
        else:
            self._record = len(self._ds.dimensions["time"])

    # -- declarations ------------------------------------------------------------------------
    def define(self, name: str, var: Variable, data=None, coordinate: bool = False) -> None:
        """Create a variable; ``data`` fills a static (time-independent) one at once."""
        for d in var.dims:
            if d not in self._ds.dimensions:
                raise ValueError(f"variable {name!r}: dimension {d!r} was not declared")
        # Integers get no fill value: xarray would turn a masked integer variable into floats.
        fill = None if var.dtype == "str" or var.dtype[0] != "f" else \
            netCDF4.default_fillvals.get(var.dtype)
        if var.dtype[0] in "iu":
            fill = False
        dtype = str if var.dtype == "str" else var.dtype
        # Every numeric variable is deflated: the static fruit meshes (20 000 faces a fruit,
        # sorted indices) are most of a file and shrink several times; level 1 costs little.
        v = self._ds.createVariable(name, dtype, var.dims, fill_value=fill,
                                    zlib=var.dtype != "str", shuffle=True, complevel=1)
        v.units = var.units
        v.long_name = var.long_name
        if data is not None:
            if var.dtype == "str":
                for i, s in enumerate(np.asarray(data, dtype=object).ravel()):
                    v[i] = str(s)
            else:
                v[...] = np.asarray(data)

    @property
    def record(self) -> int:
        """Index of the next time record."""
        return self._record

    def seek(self, record: int) -> None:
        """Continue writing at ``record`` (used by resume: later records are overwritten)."""
        self._record = int(record)

    # -- appending ---------------------------------------------------------------------------
    def append(self, time: float, values: Mapping[str, np.ndarray]) -> None:
        """One time record: ``time`` [s] and each time-dependent variable's values."""
        i = self._record
        self._ds["time"][i] = time
        for name, value in values.items():
            self._ds[name][i, ...] = value
        self._record += 1

    def write_table(self, dim: str, columns: Mapping[str, np.ndarray]) -> None:
        """(Re)write all rows of an unlimited dimension, e.g. the bruise ledger."""
        for name, value in columns.items():
            value = np.asarray(value)
            if len(value):
                self._ds[name][0:len(value), ...] = value

    def write(self, name: str, values) -> None:
        """Write a whole (non-time) variable, e.g. the per-fruit results after overlap.

        String variables take a sequence of str (written element by element, as netCDF4's
        variable-length strings require).
        """
        var = self._ds[name]
        if var.dtype is str:
            for i, s in enumerate(values):
                var[i] = str(s)
        else:
            values = np.asarray(values)
            if values.size:
                var[0:len(values), ...] = values

    def set_attrs(self, name: str | None = None, **attrs) -> None:
        target = self._ds if name is None else self._ds[name]
        for key, value in attrs.items():
            target.setncattr(key, _encode_attr(value))

    # -- checkpoints ------------------------------------------------------------------------
    def checkpoint(self, state: Mapping[str, np.ndarray], meta: Mapping[str, object]) -> None:
        """Store the complete state for resume, then sync the file to disk.

        ``state`` maps names to arrays (any shape, numeric); ``meta`` is JSON-able (step,
        time, counters). The record index at this moment is stored too.
        """
        grp = self._ds.groups.get(CHECKPOINT_GROUP) or self._ds.createGroup(CHECKPOINT_GROUP)
        for name, value in state.items():
            shape = np.shape(value)  # before ascontiguousarray, which makes 0-d arrays 1-d
            value = np.ascontiguousarray(value)
            if value.dtype == np.bool_:
                value = value.astype(np.int8)
            # Each array is stored flat along its own unlimited dimension with its shape as an
            # attribute: contact and ledger tables change length between checkpoints, and an
            # unlimited dimension can be rewritten in place without the file growing each time.
            if name not in grp.variables:
                grp.createDimension(f"n_{name}", None)
                grp.createVariable(name, value.dtype, (f"n_{name}",))
            var = grp[name]
            if var.dtype != value.dtype:
                raise ResultsFileError(f"checkpoint array {name!r} changed dtype from "
                                       f"{var.dtype} to {value.dtype}")
            if value.size:
                var[0:value.size] = value.ravel()
            var.setncattr("shape", json.dumps(list(shape)))
        grp.setncattr("names", json.dumps(sorted(state)))
        grp.setncattr("meta", json.dumps(dict(meta), default=float))
        grp.setncattr("record", self._record)
        self._ds.sync()

    def sync(self) -> None:
        self._ds.sync()

    def close(self) -> None:
        if self._ds.isopen():
            self._ds.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_checkpoint(path: str | Path) -> tuple[dict[str, np.ndarray], dict, int]:
    """The last checkpoint of a results file: (state arrays, meta, record index)."""
    try:
        ds = netCDF4.Dataset(path, "r")
    except OSError as exc:
        raise ResultsFileError(f"cannot open results file {str(path)!r}: {exc}") from None
    try:
        if CHECKPOINT_GROUP not in ds.groups:
            raise ResultsFileError(f"{str(path)!r} has no checkpoint to resume from (the run "
                                   "stopped before its first checkpoint): start it again")
        grp = ds.groups[CHECKPOINT_GROUP]
        names = json.loads(grp.getncattr("names"))
        state = {}
        for n in names:
            var = grp[n]
            shape = tuple(json.loads(var.getncattr("shape")))
            size = int(np.prod(shape)) if shape else 1
            state[n] = np.array(var[0:size]).reshape(shape)
        meta = json.loads(grp.getncattr("meta"))
        record = int(grp.getncattr("record"))
        attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
        meta.setdefault("_attrs", attrs)
        return state, meta, record
    finally:
        ds.close()
