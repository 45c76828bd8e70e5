"""The study directory: a lock, a manifest, one Parquet part per finished chunk, the table.

::

    DIR/.lock               flock: one run at a time (released by the system if it dies)
    DIR/manifest.json       the study file's text, chunking, cases, versions
    DIR/parts/part-NNNNNN.parquet   one per finished chunk, written whole (rename)
    DIR/results.parquet     every case, in case order, with the study file in its metadata
    DIR/results.csv         the same on request
    DIR/report/             figures and summary.json of ``tdsuspension study report``

Nothing else is ever written in DIR, and a DIR holding files the tool did not write is
refused.
"""

from __future__ import annotations

import json
import os
import platform
from pathlib import Path

from .._io import _reason
from ..errors import ParameterError

__all__ = ["StudyDirectory", "versions", "TABLE", "CSV", "MANIFEST"]

TABLE = "results.parquet"
CSV = "results.csv"
MANIFEST = "manifest.json"
PARTS = "parts"
LOCK = ".lock"
_OURS = {TABLE, CSV, MANIFEST, PARTS, LOCK, "report"}

try:
    import fcntl
except ImportError:     # not POSIX: no lock
    fcntl = None


def versions() -> dict[str, str]:
    """Versions of tdsuspension, Python and the libraries a table depends on."""
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for name in ("tdsuspension", "numpy", "scipy", "dask", "distributed", "pandas", "pyarrow"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


def _write_atomic(path: Path, write) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


class StudyDirectory:
    """The directory `path` of one study, locked while open.

    Parameters
    ----------
    path : str or Path
    option : str
        How the user named it, for messages (``--out``).
    """

    def __init__(self, path, *, option: str = "--out") -> None:
        self.path = Path(path)
        self.option = option
        self._fd = None
        self.created = False

    # ------------------------------------------------------------------ lock
    def open(self, *, create: bool) -> "StudyDirectory":
        where = f"{self.option} = {str(self.path)!r}"
        if self.path.exists() and not self.path.is_dir():
            raise ParameterError(f"{where} is not allowed: it is not a directory")
        if not self.path.exists():
            if not create:
                raise ParameterError(f"{where} is not allowed: no such directory")
            try:
                self.path.mkdir(parents=False)
                self.created = True
            except OSError as exc:
                raise ParameterError(f"{where} is not allowed: cannot create it ({_reason(exc)})") from None
        foreign = sorted(p.name for p in self.path.iterdir() if p.name not in _OURS and not p.name.startswith(
            (f".{TABLE}.tmp-", f".{CSV}.tmp-", f".{MANIFEST}.tmp-")))
        if foreign:
            raise ParameterError(f"{where} is not allowed: it holds {foreign[0]!r}, which this tool did not "
                                 "write; give an empty or new directory")
        if fcntl is not None:
            try:
                fd = os.open(self.path / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise ParameterError(f"{where} is not allowed: cannot create its lock ({_reason(exc)})") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                raise ParameterError(f"{where} is not allowed: another run is writing it (it holds "
                                     f"{str(self.path / LOCK)!r})") from None
            self._fd = fd
        return self

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)          # releases the flock
            self._fd = None

    def discard_if_empty(self) -> None:
        """Remove the directory again if this run created it and wrote no result into it."""
        if not self.created or self.done_chunks() or (self.path / TABLE).exists():
            return
        for name in (MANIFEST, LOCK):
            (self.path / name).unlink(missing_ok=True)
        for leftover in (self.path / PARTS, self.path):
            try:
                leftover.rmdir()
            except OSError:
                pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ manifest
    @property
    def manifest_path(self) -> Path:
        return self.path / MANIFEST

    def manifest(self) -> dict | None:
        try:
            return json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as exc:
            raise ParameterError(f"{self.option} = {str(self.path)!r} is not allowed: its {MANIFEST} cannot be "
                                 f"read ({exc})") from None

    def write_manifest(self, manifest: dict) -> None:
        text = json.dumps(manifest, indent=2)
        _write_atomic(self.manifest_path, lambda p: p.write_text(text, encoding="utf-8"))

    # ------------------------------------------------------------------ parts
    def _part(self, chunk: int) -> Path:
        return self.path / PARTS / f"part-{chunk:06d}.parquet"

    def done_chunks(self) -> set[int]:
        parts = self.path / PARTS
        if not parts.is_dir():
            return set()
        return {int(p.stem.removeprefix("part-")) for p in parts.glob("part-*.parquet")}

    def write_part(self, chunk: int, frame) -> None:
        (self.path / PARTS).mkdir(exist_ok=True)
        _write_atomic(self._part(chunk), lambda p: frame.to_parquet(p, index=False))

    def read_parts(self):
        import pandas as pd

        frames = [pd.read_parquet(self._part(c)) for c in sorted(self.done_chunks())]
        if not frames:
            return pd.DataFrame()
        frames = [f for f in frames if len(f)] or frames[:1]
        return pd.concat(frames, ignore_index=True).sort_values("case", kind="stable").reset_index(drop=True)

    # ------------------------------------------------------------------ table
    def write_table(self, frame, *, study_text: str, csv: bool) -> Path:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(frame, preserve_index=False)
        meta = dict(table.schema.metadata or {})
        meta[b"tdsuspension.study"] = study_text.encode("utf-8")
        meta[b"tdsuspension.versions"] = json.dumps(versions()).encode("utf-8")
        table = table.replace_schema_metadata(meta)
        _write_atomic(self.path / TABLE, lambda p: pq.write_table(table, p))
        if csv:
            _write_atomic(self.path / CSV, lambda p: frame.to_csv(p, index=False))
        return self.path / TABLE


def read_table(path):
    """The results table of a study directory (or of its ``results.parquet``) as a DataFrame,
    with ``attrs["study"]`` (the study file) and ``attrs["versions"]``."""
    import pyarrow.parquet as pq

    path = Path(path)
    file = path / TABLE if path.is_dir() else path
    try:
        table = pq.read_table(file)
    except (OSError, ValueError) as exc:
        raise ParameterError(f"DIR = {str(path)!r} is not allowed: no readable {TABLE} in it ({exc})") from None
    frame = table.to_pandas()
    meta = table.schema.metadata or {}
    frame.attrs["study"] = meta.get(b"tdsuspension.study", b"").decode("utf-8")
    frame.attrs["versions"] = json.loads(meta.get(b"tdsuspension.versions", b"{}") or b"{}")
    return frame


def frame_of(rows: list[dict], columns: list[str]):
    """A DataFrame of `rows` with exactly `columns` (missing values NaN)."""
    import pandas as pd

    frame = pd.DataFrame(rows, columns=columns)
    for name in ("stable",):
        if name in frame:
            frame[name] = frame[name].astype(bool)
    for name in ("case", "member", "draw", "road_seed"):
        if name in frame:
            frame[name] = frame[name].astype("int64")
    for name in ("status", "error", "controller", "kind"):
        if name in frame:
            frame[name] = frame[name].astype(str)
    if "margins_complete" in frame:    # missing (NA) for a case that has no margins
        frame["margins_complete"] = frame["margins_complete"].astype("boolean")
    return frame
