"""Writing files whole or not at all."""

from __future__ import annotations

import glob
import os
import re
import tempfile
from pathlib import Path

from .errors import OutputError


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _read_umask()  # read once: os.umask is process-wide, not safe to flip from threads


def check_target(path: str | os.PathLike, force: bool = False) -> Path:
    """Fail early, in one line, if a result cannot be written to `path` (before the work, not after it)."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"cannot write {path}: it is a directory")
    if path.exists() and not force:
        raise OutputError(f"{path} already exists (use --force to replace it)")
    parent = path.parent
    if not parent.is_dir():
        what = "is not a directory" if parent.exists() else "does not exist"
        raise OutputError(f"cannot write {path}: directory {parent} {what}")
    if not os.access(parent, os.W_OK):
        raise OutputError(f"cannot write {path}: directory {parent} is not writable")
    return path


def _alive(pid: int) -> bool:
    if os.name != "posix":
        return True  # no harmless probe elsewhere (signal 0 terminates on Windows): keep what may be in use
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        pass
    return True


def _remove_stale_temporaries(path: Path) -> None:
    """Remove the temporaries of `path` left by processes that died writing it (kill -9, a power cut):
    each is named `.NAME.PID.RANDOM.tmp`, so one whose writer is alive is kept."""
    pattern = re.compile(rf"\.{re.escape(path.name)}\.(\d+)\.[a-z0-9_]+\.tmp")
    for candidate in path.parent.glob(f".{glob.escape(path.name)}.*.tmp"):
        match = pattern.fullmatch(candidate.name)
        if match and not _alive(int(match.group(1))):
            candidate.unlink(missing_ok=True)


def atomic_write(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write to a temporary file beside `path`, then rename: never a half-written file (nor, after the
    next write, one left by a process killed while writing)."""
    path = Path(path)
    payload = data.encode() if isinstance(data, str) else data
    _remove_stale_temporaries(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp")
    try:
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; a saved file should read like any other
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
