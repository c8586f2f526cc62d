"""Numba and LLVM settings for every compilation, none of which changes a result.

:func:`apply` applies them all; ``uavintercept.jit`` calls it on import. It turns Numba's
loop vectorizer off unless ``NUMBA_LOOP_VECTORIZE`` is set, and sets LLVM's optimisation
level to 1 unless ``NUMBA_OPT`` is set: the kernels are
scalar code; the vectorizer cost a quarter of the first compilation and level 3 another fifth,
for no measurable speed, and neither changes a result (no fast-math: the same instructions'
IEEE semantics at every level; ``benchmarks/first_contact.py``, ``docs/performance.md``).
Both are process-wide Numba settings, read when Numba compiles its first function.

It caps how many operands LLVM's instruction selector merges into one memory-ordering
node (``-combiner-tokenfactor-inline-limit`` to :data:`TOKENFACTOR_LIMIT`): a fused driver
takes some 1,200 scalar arguments, most on the stack, and merging the chains of their loads
is quadratic work in LLVM's code generator; the cap only forgoes a scheduling freedom between
memory accesses, it changes no instruction's semantics, so no result.

It also gives Numba's compilation flags (``numba.core.targetconfig.TargetConfig``) an
equality test and a hash that do not build a dict of every option at each call
(:func:`quick_flags`): Numba compares the flags of a compilation at every lookup of an
overloaded function's implementation, tens of thousands of times in a first compilation of
the study's driver. The answers are Numba's own.

And it optimises the LLVM module of a function without a Python entry (a ``jit.kernel``)
once at LLVM's level, not twice as Numba does for every function
(:func:`one_pass_for_kernels`): a kernel's own machine code never runs, its optimised IR is
inlined into a driver, whose module still gets Numba's two rounds (its speed needs them).
What each of these three saves: ``benchmarks/compile_settings.py`` and
``docs/performance.md``, "The first compilation".
"""

from __future__ import annotations

import os

import numba
from numba.core import codegen, targetconfig

TOKENFACTOR_LIMIT = 128
"""LLVM's ``-combiner-tokenfactor-inline-limit`` for every compilation (LLVM's own: 2048)."""


def light_llvm() -> None:
    """LLVM's level 1 and no loop vectorizer (unless the environment says otherwise), and the
    token-factor cap."""
    if "NUMBA_LOOP_VECTORIZE" not in os.environ:
        numba.config.LOOP_VECTORIZE = 0
    if "NUMBA_OPT" not in os.environ:
        numba.config.OPT = type(numba.config.OPT)(1)  # Numba's level type (an int)
    import llvmlite.binding as llvm

    llvm.set_option("uavintercept", f"-combiner-tokenfactor-inline-limit={TOKENFACTOR_LIMIT}")


def quick_flags() -> None:
    """Numba's ``TargetConfig.__eq__`` and ``__hash__``, with the same answers for less work.

    Numba's own compare ``values()`` (a new dict of every option's value, each read through a
    property) and hash the sorted option names. Two configs of one class are equal when each
    option set in either has the same value in both, its default where it is not set (an
    option set in neither is the default in both); the hash is the same tuple's hash as
    Numba's, kept per class.
    """
    cls = targetconfig.TargetConfig
    numba_eq = cls.__eq__
    if getattr(numba_eq, "_uavintercept", False):
        return
    hashes: dict[type, int] = {}

    def __eq__(self, other):  # noqa: N807 (Numba's method)
        if type(other) is not type(self):
            return numba_eq(self, other)
        mine, theirs = self._values, other._values
        if mine == theirs:
            return True
        options = self.options
        return all(
            mine.get(k, options[k].default) == theirs.get(k, options[k].default)
            for k in mine.keys() | theirs.keys()
        )

    def __hash__(self):  # noqa: N807
        kind = type(self)
        if kind not in hashes:
            hashes[kind] = hash(tuple(sorted(self.options)))
        return hashes[kind]

    __eq__._uavintercept = True
    __eq__.numba, __hash__.numba = numba_eq, cls.__hash__  # (Numba's, for tests and benchmarks)
    cls.__eq__, cls.__hash__ = __eq__, __hash__


ENTRY_PREFIXES = ("_ZN7cpython", "cfunc.", "__ufunc__.", "__gufunc__.")
"""How Numba names the entry points it wraps a function in: the Python wrapper (the
``cpython`` namespace, mangled), a ``@cfunc``'s and ``@vectorize``/``@guvectorize``'s."""


def has_python_entry(module) -> bool:
    """Whether an LLVM module defines an entry point (:data:`ENTRY_PREFIXES`): code that runs
    from outside compiled code, so its own machine code is run."""
    return any(
        fn.name.startswith(ENTRY_PREFIXES) and not fn.is_declaration for fn in module.functions
    )


def one_pass_for_kernels() -> None:
    """Numba's ``CPUCodeLibrary._optimize_final_module`` with its first round only (its
    "cheap" module pipeline) for a module without an entry point; Numba's own for the rest.

    Numba runs its module pipeline twice: once to inline reference-count operations into one
    function, then again after pruning them. A module without an entry point (a kernel, or an
    implementation Numba compiles for an overload) is only linked into its callers' modules,
    where both rounds run again over it; a second round in its own module is work repeated.
    """
    cls = codegen.CPUCodeLibrary
    numba_optimize = cls._optimize_final_module
    if getattr(numba_optimize, "_uavintercept", False):
        return

    def _optimize_final_module(self) -> None:
        if not numba.config.LLVM_REFPRUNE_PASS or has_python_entry(self._final_module):
            numba_optimize(self)
            return
        cg = self._codegen
        mpm, pb = cg._module_pass_manager(
            loop_vectorize=cg._loopvect, slp_vectorize=False, opt=cg._opt_level, cost="cheap"
        )
        with self._recorded_timings.record("Module passes (one round, a kernel)", pb):
            mpm.run(self._final_module, pb)

    _optimize_final_module._uavintercept = True
    _optimize_final_module.numba = numba_optimize  # (Numba's, for benchmarks)
    cls._optimize_final_module = _optimize_final_module


def apply() -> None:
    """Apply every setting of this module (again: a no-op)."""
    light_llvm()
    quick_flags()
    one_pass_for_kernels()
