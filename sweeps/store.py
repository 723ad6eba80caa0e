"""A directory of finished runs, one netCDF file per run, named by a hash of its configuration.

The hash covers everything that determines a run's result: the scenario name, every resolved
parameter (defaults included, so changing a default is a new run), the seed and the producedem
code (its version and a fingerprint of its source, ``results.provenance.code_version``, so a
changed source checkout runs again). Files are written to a temporary name in the same
directory and renamed when complete (``os.replace`` is atomic on POSIX), so a sweep killed at
any moment leaves only complete files; rerunning the sweep skips them.
"""

from __future__ import annotations

import hashlib
import json
import os
import uuid
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import xarray as xr

from producedem.core.errors import ProducedemError

#: Global attributes a stored run carries (so a file can be matched to its configuration).
HASH_ATTR = "producedem_sweep_hash"
CONFIG_ATTR = "producedem_sweep_configuration"


class StoreError(ProducedemError):
    """A run store that cannot be used (the message names the directory or file)."""


def _plain(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    return value


def canonical_configuration(scenario: str, params: Mapping[str, object], seed: int | None,
                            version: str) -> str:
    """The configuration as canonical JSON (sorted keys, floats written exactly)."""
    doc = {"scenario": scenario, "parameters": _plain(dict(params)), "seed": _plain(seed),
           "producedem": version}
    return json.dumps(doc, sort_keys=True, separators=(",", ":"), default=repr)


def configuration_hash(scenario: str, params: Mapping[str, object], seed: int | None = None,
                       version: str | None = None) -> str:
    """32 hex digits of SHA-256 over :func:`canonical_configuration`."""
    if version is None:
        from producedem.results.provenance import code_version

        version = code_version()
    text = canonical_configuration(scenario, params, seed, version)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _encode_attr(value):
    """netCDF attributes are numbers, strings or numeric arrays: everything else as JSON."""
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, str | int | float | np.integer | np.floating):
        return value
    if isinstance(value, np.ndarray) and value.dtype.kind in "iuf":
        return value
    if isinstance(value, list | tuple) and value and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value):
        return list(value)
    return json.dumps(_plain(value), sort_keys=True, default=repr)


def netcdf_ready(ds: xr.Dataset) -> xr.Dataset:
    """A shallow copy of ``ds`` whose attributes netCDF can hold (booleans, dicts, None...)."""
    out = ds.copy(deep=False)
    out.attrs = {k: _encode_attr(v) for k, v in ds.attrs.items()}
    for name in list(out.variables):
        out[name].attrs = {k: _encode_attr(v) for k, v in ds[name].attrs.items()}
        if out[name].dtype == bool:
            # netCDF has no boolean type; keep the meaning in an attribute.
            out[name] = out[name].astype("i1").assign_attrs(
                {**out[name].attrs, "producedem_dtype": "bool"})
    return out


def _decode_bools(ds: xr.Dataset) -> xr.Dataset:
    for name in list(ds.variables):
        if ds[name].attrs.get("producedem_dtype") == "bool":
            attrs = {k: v for k, v in ds[name].attrs.items() if k != "producedem_dtype"}
            ds[name] = ds[name].astype(bool).assign_attrs(attrs)
    return ds


class RunStore:
    """Finished runs in ``directory`` (created if missing), one ``<hash>.nc`` per run."""

    SUFFIX = ".nc"

    def __init__(self, directory: str | os.PathLike) -> None:
        self.directory = Path(directory)
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StoreError(f"cannot create the sweep store {str(self.directory)!r}: "
                             f"{exc}") from None
        if not os.access(self.directory, os.W_OK):
            raise StoreError(f"the sweep store {str(self.directory)!r} is not writable")

    def path(self, key: str) -> Path:
        return self.directory / f"{key}{self.SUFFIX}"

    def keys(self) -> set[str]:
        """Hashes of the complete files (temporary files of runs in flight are not listed)."""
        return {p.name[:-len(self.SUFFIX)] for p in self.directory.glob(f"*{self.SUFFIX}")
                if not p.name.startswith(".")}

    def __contains__(self, key: str) -> bool:
        return self.path(key).is_file()

    def load(self, key: str) -> xr.Dataset | None:
        """The stored run (fully read, file closed), or None if absent or not readable.

        A file whose recorded hash differs from its name (copied or renamed by hand) counts as
        absent, so that the run is redone rather than attributed to the wrong configuration.
        """
        path = self.path(key)
        if not path.is_file():
            return None
        try:
            with xr.open_dataset(path, engine="netcdf4") as ds:
                ds = ds.load()
        except (OSError, ValueError, RuntimeError):
            return None
        if ds.attrs.get(HASH_ATTR) != key:
            return None
        return _decode_bools(ds)

    def save(self, key: str, ds: xr.Dataset, configuration: str,
             extra_attrs: Mapping[str, object] | None = None) -> Path:
        """Write run ``key`` atomically: a temporary file in the store, then a rename."""
        out = netcdf_ready(ds)
        out.attrs.update({HASH_ATTR: key, CONFIG_ATTR: configuration})
        out.attrs.update({k: _encode_attr(v) for k, v in (extra_attrs or {}).items()})
        final = self.path(key)
        tmp = self.directory / f".{key}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp"
        try:
            out.to_netcdf(tmp, engine="netcdf4")
            os.replace(tmp, final)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        return final
