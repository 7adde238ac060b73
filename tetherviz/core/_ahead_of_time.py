"""The core's two entry points compiled ahead of time, so that a short command starts without numba.

Importing numba and loading its cached kernels takes about 0.7 s of a 1 s `tetherviz simulate`; the
same kernels built once into an extension module load in a millisecond. `build()` makes that
module with numba's ahead-of-time compiler from the very kernels the JIT runs (thin exported
trampolines around `_kernels.integrate` and `_kernels.recover_frames`, each callee keeping its own
fastmath flags, the GIL released as `nogil` does), for this machine's CPU. It lives in the user's
cache under a key of the kernels' sources, numba, Python and the CPU, so a change of any of them
makes it stale and `load()` falls back to the JIT (`_compiled`). The command line runs `build()` in
a child process (`build_command()`) after a command that had to load the JIT kernels: once after an
install or a change of the kernels.

Loading imports nothing but the standard library; only `build()` imports numba.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.machinery
import importlib.util
import os
import platform
import shutil
import sys
import tempfile
from pathlib import Path

MODULE_NAME = "_tetherviz_kernels"
SOURCES = ("_kernels.py", "_layout.py", "_dop853.py", "_bundles.py")  # what the compiled code is made from
FAILED_MARKER = "failed.txt"  # a build that failed for a key says why here and is not retried
CACHE_DIR_VARIABLE = "TETHERVIZ_CACHE_DIR"
# Builds kept in the cache, newest first: two installs (or checkouts) sharing it must not evict each other
KEPT_BUILDS = 4


def cache_dir() -> Path:
    """Where built modules are kept: $TETHERVIZ_CACHE_DIR, else the user's cache directory."""
    if os.environ.get(CACHE_DIR_VARIABLE):
        return Path(os.environ[CACHE_DIR_VARIABLE])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "tetherviz"


@functools.cache
def host_cpu() -> str:
    """The host CPU's model and features (Linux), or "" where they cannot be read cheaply: the module
    is then compiled for a generic CPU of the architecture, which any machine sharing the cache runs."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as info:
            lines = [line for line in info.read(65536).splitlines() if line.startswith(("model name", "flags"))]
    except OSError:
        return ""
    return "\n".join(sorted(set(lines)))


def _numba_version_stamp() -> bytes:
    spec = importlib.util.find_spec("numba")  # finds the package without importing it
    if spec is None or spec.origin is None:
        return b"no numba"
    return Path(spec.origin).with_name("_version.py").read_bytes()


@functools.cache
def key() -> str:
    """Names the build of these kernels, this numba, this Python and this CPU."""
    digest = hashlib.sha256()
    here = Path(__file__).parent
    for name in SOURCES:
        digest.update((here / name).read_bytes())
    for part in (_numba_version_stamp(), sys.version.encode(), platform.machine().encode(), host_cpu().encode()):
        digest.update(part)
    return digest.hexdigest()[:20]


def build_dir() -> Path:
    return cache_dir() / key()


def module_path() -> Path:
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    return build_dir() / f"{MODULE_NAME}{suffix}"


def load():
    """The built module for the current key, or None when it is not built (or cannot be loaded)."""
    path = module_path()
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location(MODULE_NAME, path)
    if spec is None or spec.loader is None:
        return None
    try:
        module = importlib.util.module_from_spec(spec)  # an extension module is loaded here
        spec.loader.exec_module(module)
    except ImportError:  # e.g. a file truncated by a full disk: the JIT kernels work, and the next build replaces it
        path.unlink(missing_ok=True)
        return None
    return module


def build_failure() -> str | None:
    """Why the build for the current key failed, if it did (it is then not tried again)."""
    marker = build_dir() / FAILED_MARKER
    return marker.read_text(encoding="utf-8").strip() if marker.is_file() else None


def worth_building() -> bool:
    """Whether a build for the current key is missing and has not already failed."""
    return not module_path().is_file() and build_failure() is None


def build_command() -> list[str]:
    """The child process that runs `main()` (not `-m`: this module is imported with the package)."""
    return [sys.executable, "-c", "from tetherviz.core._ahead_of_time import main; raise SystemExit(main())"]


def _export_trampoline(dispatcher):
    """A plain function calling `dispatcher` with its own parameters: exported, it keeps the callee's
    compile flags (fastmath) instead of compiling its body again with the exporter's defaults."""
    names = ", ".join(dispatcher.py_func.__code__.co_varnames[: dispatcher.py_func.__code__.co_argcount])
    namespace = {"kernel": dispatcher}
    exec(f"def {dispatcher.__name__}({names}):\n    return kernel({names})\n", namespace)  # noqa: S102
    return namespace[dispatcher.__name__]


def _signatures():
    """The exported entry points' types, the argument bundles of `_bundles` typed once each."""
    from numba import types

    from . import _bundles

    real, integer = types.float64, types.int64
    vector, matrix, stack = types.float64[::1], types.float64[:, ::1], types.float64[:, :, ::1]
    chain = types.NamedTuple((vector, integer, integer, vector, vector), _bundles.Chain)
    profile = types.NamedTuple((vector, vector, integer), _bundles.Profile)
    frames = types.NamedTuple((stack, stack, matrix, stack, matrix), _bundles.Frames)
    control = types.NamedTuple((real, vector, real, real, integer), _bundles.Control)
    outputs = types.NamedTuple((vector, matrix), _bundles.Outputs)
    samples = types.NamedTuple((matrix, real, types.int64[::1]), _bundles.Samples)
    integrate = types.Tuple((integer, real, real, integer, integer))(
        real, vector, real, real, chain, profile, control, outputs, integer, samples, integer
    )
    recover_frames = types.none(matrix, chain, profile, frames)
    return {"integrate": integrate, "recover_frames": recover_frames}


def build() -> Path:
    """Compile the module for the current key into the cache (atomically); older builds beyond
    KEPT_BUILDS are removed."""
    import numba.pycc.compiler
    from numba.core.compiler import Flags
    from numba.pycc import CC

    from . import _kernels

    class ReleasingTheGil(Flags):  # the exporter's flags, with the GIL released like the JIT's nogil kernels
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.release_gil = True

    # pycc has no option for it: its compiler's Flags class is replaced, in this build process only
    numba.pycc.compiler.Flags = ReleasingTheGil  # type: ignore[misc]
    target = module_path()
    cache_dir().mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=cache_dir(), prefix=".building-") as scratch:
        compiler = CC(MODULE_NAME)
        compiler.output_dir = scratch
        compiler.target_cpu = "host" if host_cpu() else ""  # the CPU named in the key
        for name, signature in _signatures().items():
            compiler.export(name, signature)(_export_trampoline(getattr(_kernels, name)))
        compiler.compile()
        built = next(Path(scratch).glob(f"{MODULE_NAME}*"))
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(built, target)
    (target.parent / FAILED_MARKER).unlink(missing_ok=True)
    remove_old_builds(keep=target.parent)
    return target


def remove_old_builds(keep: Path) -> None:
    """Remove all but the KEPT_BUILDS newest builds (by when they were built), never `keep`."""
    builds = [d for d in cache_dir().iterdir() if d.is_dir() and not d.name.startswith(".") and d != keep]
    builds.sort(key=lambda d: d.stat().st_mtime, reverse=True)
    for old in builds[KEPT_BUILDS - 1 :]:
        shutil.rmtree(old, ignore_errors=True)


def main() -> int:
    """The build process (`build_command()`): make sure the module for the current key is built
    (building it if missing), or record why the build failed; prints the module's path."""
    if load() is not None:
        print(module_path())
        return 0
    try:
        path = build()
    except Exception as exc:  # any failure (no C compiler, no space...): recorded, and the JIT is used
        reason = f"{type(exc).__name__}: {exc}".strip().splitlines()[0][:300]
        try:
            build_dir().mkdir(parents=True, exist_ok=True)
            (build_dir() / FAILED_MARKER).write_text(reason + "\n", encoding="utf-8")
        except OSError:
            pass
        print(reason, file=sys.stderr)
        return 1
    print(path)
    return 0
