"""Writing a report directory without ever losing a file that is not the report's.

The target is taken under a lock (:class:`TargetLock`), an existing directory is accepted
only if it is an earlier report holding nothing but its own files (:func:`earlier_report`),
and the finished report is moved into place by renames that replace nothing unchecked
(:func:`move_into_place`).
"""

from __future__ import annotations

import errno
import json
import os
import stat
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from ...errors import ParameterError

try:
    import fcntl
except ImportError:     # not POSIX: no lock, the checks at the move remain
    fcntl = None

__all__ = ["MARKER", "TargetLock", "earlier_report", "make_parents", "move_into_place",
           "remove_created", "sibling", "written_files", "reason"]

#: Written to results.json so that a later run recognises a directory it may replace.
MARKER = "tdsuspension-reproduction"

#: The files of a report written before results.json listed them, accepted by name only.
_LEGACY_FILES = frozenset({"report.html", "report.md", "results.json"})

#: Largest results.json read when checking an earlier report, bytes (a full run writes a few MB).
_MAX_RESULTS_BYTES = 256 << 20

#: Longest part of the target's name used in the names of the files kept beside it, so
#: that ``.NAME.partial-XXXXXXXX`` still fits the file system's name limit.
_SIBLING_NAME_CHARS = 200


def reason(exc: OSError) -> str:
    """The system's words for `exc` (e.g. ``"Permission denied"``)."""
    return exc.strerror or str(exc)


def sibling(out: Path, kind: str) -> str:
    """The name of a file kept beside `out` (``.NAME.lock``, ``.NAME.partial-``...)."""
    return f".{out.name[:_SIBLING_NAME_CHARS]}.{kind}"


def written_files(directory: Path) -> list[str]:
    """Every file below `directory`, as sorted relative POSIX paths."""
    return sorted(p.relative_to(directory).as_posix() for p in directory.rglob("*") if p.is_file())


def _listed_files(data: dict) -> set[str] | None:
    """The files an earlier report says it wrote; None if it predates that list."""
    metadata = data.get("metadata")
    listed = metadata.get("files") if isinstance(metadata, dict) else None
    if listed is None:
        return None
    if not isinstance(listed, list):
        listed = []
    return {f for f in listed if isinstance(f, str) and f and not f.startswith("/")
            and all(part not in ("", ".", "..") for part in f.split("/"))} | {"results.json"}


def _report_entries(directory: Path, listed: set[str] | None) -> tuple[list[str], list[str], list[str]]:
    """(files, directories, foreign) of an earlier report, as relative paths; `foreign`
    holds every entry it did not write (a symbolic link, a FIFO, a file not listed...)."""
    if listed is None:
        def ours(rel: str) -> bool:
            return rel in _LEGACY_FILES or (rel.startswith("figures/") and rel.count("/") == 1
                                            and rel.endswith(".png"))

        allowed_dirs = {"figures"}
    else:
        def ours(rel: str) -> bool:
            return rel in listed

        allowed_dirs = {"/".join(f.split("/")[:i]) for f in listed for i in range(1, f.count("/") + 1)}
    files: list[str] = []
    dirs: list[str] = []
    foreign: list[str] = []

    def walk(path: Path, prefix: str) -> None:
        with os.scandir(path) as entries:
            for entry in sorted(entries, key=lambda e: e.name):
                rel = prefix + entry.name
                if entry.is_dir(follow_symlinks=False):
                    if rel in allowed_dirs:
                        dirs.append(rel)
                        walk(Path(entry.path), rel + "/")
                    else:
                        foreign.append(rel + "/")
                elif entry.is_file(follow_symlinks=False) and ours(rel):
                    files.append(rel)
                else:
                    foreign.append(rel)

    walk(directory, "")
    return files, dirs, foreign


def _read_marker(path: Path) -> bytes:
    """The bytes of a results.json that is a regular file (never blocks on a FIFO)."""
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOFOLLOW", 0))
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise OSError(errno.EINVAL, "not a regular file")
        with os.fdopen(os.dup(fd), "rb") as stream:
            return stream.read(_MAX_RESULTS_BYTES + 1)
    finally:
        os.close(fd)


def earlier_report(out: Path, refuse: Callable[[str], ParameterError]) -> tuple[list[str], list[str]] | None:
    """None if `out` does not exist; the files and directories of the earlier report it is
    if it is one holding nothing else; a ParameterError otherwise."""
    try:
        mode = os.lstat(out).st_mode
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise refuse(f"cannot use the directory ({reason(exc)})") from None
    not_ours = "it exists and is not a tdsuspension report"
    again = "choose a new directory"
    if stat.S_ISLNK(mode):
        raise refuse(f"{not_ours} (it is a symbolic link); {again}")
    if not stat.S_ISDIR(mode):
        raise refuse(f"{not_ours} (it is a file); {again}")
    marker = out / "results.json"
    try:
        raw = _read_marker(marker)
    except FileNotFoundError:
        raise refuse(f"{not_ours} (it holds no results.json); {again}") from None
    except OSError as exc:
        raise refuse(f"{not_ours} (cannot read its results.json: {reason(exc)}); {again}") from None
    try:
        if len(raw) > _MAX_RESULTS_BYTES:
            raise ValueError("too large")
        data = json.loads(raw.decode("utf-8"))
    except (ValueError, RecursionError):
        data = None
    if not isinstance(data, dict) or data.get("generator") != MARKER:
        raise refuse(f"{not_ours} (its results.json is not a report's); {again}")
    try:
        files, dirs, foreign = _report_entries(out, _listed_files(data))
    except OSError as exc:
        raise refuse(f"cannot list the earlier report it holds ({reason(exc)})") from None
    if foreign:
        names = ", ".join(foreign[:8]) + (f" and {len(foreign) - 8} more" if len(foreign) > 8 else "")
        raise refuse(f"it is an earlier tdsuspension report but holds files that tdsuspension did not "
                     f"write ({names}), which replacing it would delete; move them out or {again}")
    return files, dirs


class TargetLock:
    """An exclusive lock on the target directory, held in ``.NAME.lock`` beside it.

    ``flock`` locks are released by the system when the process dies, so a killed run never
    blocks the next one. The lock file is removed on release only if this run created it
    (while still holding it; a run that opened the removed file sees that and retries).
    """

    def __init__(self, out: Path, refuse: Callable[[str], ParameterError]) -> None:
        self.path = out.parent / sibling(out, "lock")
        self.refuse = refuse
        self.fd: int | None = None
        self.created = False

    def __enter__(self) -> "TargetLock":
        if fcntl is None:       # no flock on this platform: the checks at the move remain
            return self
        flags = os.O_RDWR | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOFOLLOW", 0)
        for _ in range(100):
            created = False
            try:
                fd = os.open(self.path, flags | os.O_CREAT | os.O_EXCL, 0o666)
                created = True
            except FileExistsError:
                try:
                    fd = os.open(self.path, flags)
                except FileNotFoundError:
                    continue    # its holder removed it meanwhile
                except OSError as exc:
                    raise self.refuse(f"cannot use the lock file {str(self.path)!r} ({reason(exc)})") from None
            except OSError as exc:
                raise self.refuse(f"cannot create the lock file {str(self.path)!r} ({reason(exc)})") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise self.refuse(
                        f"another tdsuspension run is writing it (it holds the lock {str(self.path)!r}); "
                        "wait for it to finish or choose another directory") from None
                raise self.refuse(f"cannot lock {str(self.path)!r} ({reason(exc)})") from None
            try:
                current = os.stat(self.path, follow_symlinks=False)
            except FileNotFoundError:
                current = None
            if current is not None and os.path.samestat(os.fstat(fd), current):
                self.fd, self.created = fd, created
                return self
            os.close(fd)      # locked a file its holder had just removed: try the new one
        raise self.refuse(f"cannot take the lock {str(self.path)!r}: it keeps changing")

    def __exit__(self, *exc_info) -> None:
        if self.fd is None:
            return
        try:
            if self.created:
                os.unlink(self.path)
        except OSError:
            pass
        finally:
            os.close(self.fd)
            self.fd = None


def make_parents(directory: Path, refuse: Callable[[str], ParameterError]) -> list[Path]:
    """Create `directory` and its missing parents; return those created, outermost first."""
    missing = []
    while not os.path.lexists(directory):
        missing.append(directory)
        directory = directory.parent
    created: list[Path] = []
    for path in reversed(missing):
        try:
            os.mkdir(path)
        except FileExistsError:
            if not path.is_dir():
                remove_created(created)
                raise refuse(f"{str(path)!r} is a file, not a directory") from None
            continue
        except OSError as exc:
            remove_created(created)
            raise refuse(f"cannot create the directory {str(path)!r} ({reason(exc)})") from None
        created.append(path)
    return created


def remove_created(created: Sequence[Path]) -> None:
    """Remove the directories a run created, innermost first, as long as they are empty."""
    for path in reversed(created):
        try:
            os.rmdir(path)
        except OSError:
            return


def _remove_report(directory: Path, files: Sequence[str], dirs: Sequence[str],
                   say: Callable[[str], None]) -> None:
    """Delete an earlier report file by file: only what was checked to be its own."""
    for rel in files:
        try:
            os.unlink(directory / rel)
        except OSError:
            pass
    for rel in sorted(dirs, key=lambda d: d.count("/"), reverse=True):
        try:
            os.rmdir(directory / rel)
        except OSError:
            pass
    try:
        os.rmdir(directory)
    except OSError:
        say(f"kept {directory}: files were added to the earlier report while it was replaced")


def move_into_place(tmp: Path, out: Path, refuse: Callable[[str], ParameterError],
                    say: Callable[[str], None]) -> None:
    """Move the finished report `tmp` to `out`, replacing only an earlier report.

    `out` is checked again here: it may have been created or changed during the run. A new
    target is taken by a rename, which fails if a file or a non-empty directory has
    appeared there since (an empty one, holding nothing, is replaced); an earlier report is
    renamed aside (onto an empty directory of ours), checked once more and deleted file by
    file, so nothing that was not checked is ever removed.
    """
    earlier = earlier_report(out, refuse)
    if earlier is None:
        try:
            os.rename(tmp, out)
        except OSError as exc:
            raise refuse(f"it was created during the run ({reason(exc)}); nothing in it was changed: "
                         "choose a new directory") from None
        return
    aside = Path(tempfile.mkdtemp(prefix=sibling(out, "old-"), dir=out.parent))
    try:
        os.rename(out, aside)
    except OSError as exc:
        os.rmdir(aside)
        raise refuse(f"cannot move the earlier report aside ({reason(exc)})") from None
    try:
        files, dirs = earlier_report(aside, refuse)
        os.rename(tmp, out)
    except BaseException as exc:
        try:
            os.rename(aside, out)
        except OSError:
            raise refuse(f"it changed while the report was replaced; the earlier report was kept in "
                         f"{str(aside)!r} and nothing was deleted") from None
        if isinstance(exc, OSError):
            raise refuse(f"it changed while the report was replaced ({reason(exc)}); nothing in it "
                         "was changed") from None
        raise
    _remove_report(aside, files, dirs, say)
