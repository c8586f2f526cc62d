"""How the batch kernels are compiled (shared options).

- ``parallel=PRANGE_ONLY``: only the ``prange`` loop over episodes runs in parallel; Numba
  does not turn a kernel's array allocations into parallel loops of their own (each one
  compiled apart).
- The per-episode functions shared by the loop's batch kernels and the fused kernel
  (``kernels.rollout``) are compiled with ``_nrt=False``: without reference counting, a call
  passes its dozens of arrays without touching their counts. They, and everything they call,
  must not allocate; their scratch arrays are passed in. They are also compiled with
  ``forceinline=True`` (LLVM's ``alwaysinline``, inherited by what they call): each array
  is passed as some ten scalars, so a call with dozens of arrays would spend hundreds of
  cycles on its arguments, and inlined, the caller's arrays are used in place.
"""

PRANGE_ONLY = {
    "comprehension": False,
    "reduction": False,
    "inplace_binop": False,
    "setitem": False,
    "numpy": False,
    "stencil": False,
    "fusion": False,
    "prange": True,
}
