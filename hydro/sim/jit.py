"""How the kernels are compiled: the numba options of the step's functions, in one place.

numba keeps a reference count on every array, and a function that takes a named tuple of arrays counts each of
them up at its entry and down at its exit. For the model's 36 arrays and the state's 23 that is some 60 atomic
operations per call, and numba's pass that removes such pairs does not remove them here: the look-up of the table
cost 0.5 µs per call in its entry alone, the whole step several times its arithmetic. The functions of the step
never allocate (their work arrays are made once per batch chunk, :func:`hydro.sim.kernel.work_arrays`), and the
arrays they see are kept alive by their caller for the length of the call; so they are compiled without numba's
reference counting (:func:`hot`). A function so compiled cannot allocate an array (numba refuses to compile it)
and must not return one to a caller that counts references (the caller would count down what was never counted
up): the step's functions return numbers and booleans only, and the one that returns an array view
(:func:`hydro.sim.kernel._take`) is inlined into its callers, which compile it with their own options. Checked with
``NUMBA_NRT_STATS=1``: stepping single and vector envs and ``advance`` for hundreds of steps leaves no live
allocation, and the observations are those of the counting build to the bit.

numba's cache is keyed on each function's own source file: after editing the options here, clear it
(``find . -name "*.nbi" -o -name "*.nbc" | xargs rm -f``), or the other modules' cached code keeps the old options.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

FASTMATH = {"reassoc", "contract", "arcp", "nsz"}
"""LLVM fast-math flags of the kernels: reordering for SIMD, but NaN and infinity stay detectable."""

NO_REFCOUNT: dict[str, Any] = {"_nrt": False}
"""numba's option that compiles a function without reference counting (nor allocation)."""


def hot(fastmath: bool = False, inline: str = "never") -> Any:
    """The decorator of a function of the step: ``njit`` cached, numpy's error model, no reference counting.

    ``fastmath``: with :data:`FASTMATH`; ``inline``: numba's inlining ("always" inlines it into its callers, which
    then compile it with their own options).
    """
    options: dict[str, Any] = dict(cache=True, error_model="numpy", fastmath=FASTMATH if fastmath else False,
                                   inline=inline, **NO_REFCOUNT)
    return njit(**options)


def record(dtype: np.dtype, **values: Any) -> np.ndarray:
    """A parameter block for the kernels: a (1,) structured array of ``dtype``, every field named and given.

    The kernels read it by name (``par[0].max_thrust_n``), where a packed float array was read by offset.
    """
    missing, unknown = sorted(set(dtype.names or ()) - set(values)), sorted(set(values) - set(dtype.names or ()))
    if missing or unknown:
        raise ValueError(f"record of {dtype.names}: missing {missing}, unknown {unknown}")
    out = np.zeros(1, dtype=dtype)
    for name, v in values.items():
        out[0][name] = v
    return out
