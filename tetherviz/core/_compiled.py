"""The numerical core's two entry points, `integrate` and `recover_frames`: from the module compiled
ahead of time when it is built for these kernels on this machine (`_ahead_of_time`; no numba import,
so a short command starts in a fraction of the time), else numba's JIT kernels (`_kernels`). Both are
compiled from the same source for the same CPU and agree to rounding (the two compilers may contract
a multiply-add differently: 1.5e-13 apart seen). The choice is made at the first simulation of a process;
TETHERVIZ_KERNELS=jit forces the JIT.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable

from . import _ahead_of_time
from .errors import ParameterError

KERNELS_VARIABLE = "TETHERVIZ_KERNELS"
CHOICES = ("auto", "jit")
AHEAD_OF_TIME, JIT = "ahead-of-time", "jit"
COMPILING = "compiling the simulation kernels, first run only"  # what every front end says, once
_when_compiling: list[Callable[[], None]] = []  # the one way of saying it this process was given


def when_compiling(say: Callable[[], None]) -> None:
    """Have `say()` called once, when numba starts compiling the JIT kernels in this process: on a
    first run only (later runs load them from numba's cache; the kernels built ahead of time never
    compile). A later call replaces the earlier `say`: the line is said once however many ask."""
    _when_compiling[:] = [say]


def _listen_for_compiling() -> None:
    from numba.core import event

    class FirstCompile(event.Listener):
        said = False

        def on_start(self, _event):  # numba signals a compilation, never a load from its cache
            if not self.said:
                self.said = True
                for say in _when_compiling:
                    say()

        def on_end(self, _event):
            pass

    event.register("numba:compile", FirstCompile())


@functools.cache
def kernels():
    """The module whose `integrate` and `recover_frames` this process runs (chosen once)."""
    module = None if forced_jit() or os.environ.get("NUMBA_DISABLE_JIT") == "1" else _ahead_of_time.load()
    if module is None:
        _listen_for_compiling()
        from . import _kernels as module
    return module


def forced_jit() -> bool:
    """Whether TETHERVIZ_KERNELS asks for numba's JIT ("jit"), not the choice above ("auto", the default)."""
    choice = os.environ.get(KERNELS_VARIABLE, "auto") or "auto"
    if choice not in CHOICES:
        raise ParameterError(KERNELS_VARIABLE, f"{choice!r} is not one of the allowed values: {', '.join(CHOICES)}")
    return choice == "jit"


def kind() -> str:
    """AHEAD_OF_TIME or JIT: which kernels this process runs."""
    return JIT if kernels().__name__.endswith("._kernels") else AHEAD_OF_TIME


def jit_loaded() -> bool:
    """Whether this process loaded (or compiled) the JIT kernels: what a built module would have saved."""
    if kernels.cache_info().currsize == 0 or kind() != JIT:
        return False
    return bool(getattr(kernels().integrate, "signatures", ()))
