"""The house rules of the source tree (issue 24): imports run downward only, dependencies are
used through their public API, and importing the package changes nothing for the rest of
the process."""

from __future__ import annotations

import ast
import json
import os
import re
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import pytest

SRC = Path(__file__).parents[1] / "src"
PACKAGE = SRC / "uavintercept"
DEPENDENCIES = ("numba", "llvmlite", "numpy")
NAMEDTUPLE_API = {"_replace", "_fields", "_asdict", "_make", "_field_defaults"}
CONFIG_SETTER = "compile/settings.py"  # sets numba.config while the package compiles, only
PRIVATE_OPTIONS = {
    # numba.njit's ``_nrt``: reference counting off for the kernels and the fused driver,
    # which allocate nothing. Numba's own sources use it; without it the study's step runs
    # 2.8-4.5x slower (compile/jit.py, docs/performance.md). The one such option allowed.
    "_nrt",
}


def modules() -> dict[str, Path]:
    """Every module of the package by dotted name."""
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def imports_of(name: str, path: Path, known: dict[str, Path]) -> set[str]:
    """The package's modules that module ``name`` imports anywhere (top level, functions,
    ``TYPE_CHECKING`` blocks alike)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                origin = ".".join(base + ([node.module] if node.module else []))
            else:
                origin = node.module or ""
            targets = [f"{origin}.{a.name}" if f"{origin}.{a.name}" in known else origin
                       for a in node.names]  # fmt: skip
        else:
            continue
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target:
                found.add(target)
    return found


def unit(module: str) -> str:
    """The package-level unit of a module: ``uavintercept.<first part>``, or the top."""
    return ".".join(module.split(".")[:2])


def package_graph() -> tuple[dict[str, set[str]], dict[tuple[str, str], set[str]]]:
    known = modules()
    edges, why = defaultdict(set), defaultdict(set)
    for name, path in known.items():
        for target in imports_of(name, path, known):
            a, b = unit(name), unit(target)
            if a != b:
                edges[a].add(b)
                why[(a, b)].add(f"{name} imports {target}")
    return edges, why


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one unit (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                on.discard(w)
                part.append(w)
                if w == v:
                    break
            if len(part) > 1:
                out.append(sorted(part))

    for v in sorted(set(edges) | {w for ws in edges.values() for w in ws}):
        if v not in index:
            visit(v)
    return out


def test_no_package_imports_one_that_imports_it():
    """The packages (and top-level modules) of ``uavintercept`` form no cycle of imports,
    counting imports inside functions and for type checking."""
    edges, why = package_graph()
    found = cycles(edges)
    detail = [
        f"{a} -> {b}: {sorted(why[(a, b)])[:3]}"
        for part in found
        for a in part
        for b in part
        if b in edges.get(a, ())
    ]
    assert not found, "import cycles:\n" + "\n".join(detail)
    assert "uavintercept" not in {b for ws in edges.values() for b in ws} - {"uavintercept"}, (
        "a module imports the package's top level (import what it needs from its module)"
    )


def test_the_layers_import_downward():
    """The state imports no layer; the strategies never import the game; the simulation
    never imports plotting, learning or distributed computing."""
    edges, why = package_graph()
    state_needs = edges.get("uavintercept.state", set())
    for layer in ("game", "rules", "strategies", "records", "experiments", "viz", "envs"):
        assert f"uavintercept.{layer}" not in state_needs, why[("uavintercept.state", layer)]
    assert "uavintercept.game" not in edges.get("uavintercept.strategies", set())
    assert edges.get("uavintercept.compile", set()) <= {
        "uavintercept.machine",
        "uavintercept.files",
    }
    heavy = ("matplotlib", "gymnasium", "pettingzoo", "dask", "distributed", "optuna")
    for name, path in modules().items():
        if unit(name) in ("uavintercept.game", "uavintercept.rules", "uavintercept.state",
                          "uavintercept.strategies", "uavintercept.compile"):  # fmt: skip
            tree = ast.parse(path.read_text(encoding="utf-8"))
            for node in ast.walk(tree):
                if isinstance(node, ast.Import | ast.ImportFrom):
                    roots = [a.name for a in node.names] if isinstance(node, ast.Import) else [
                        node.module or ""]  # fmt: skip
                    assert not any(r.split(".")[0] in heavy for r in roots), (name, roots)


def own_private_names() -> set[str]:
    """The underscore names the package defines itself (functions, classes, attributes it
    assigns, keyword parameters), which its code may use freely."""
    names = set(NAMEDTUPLE_API)
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                names.add(node.name)
                if not isinstance(node, ast.ClassDef):
                    names.update(a.arg for a in node.args.args + node.args.kwonlyargs)
            elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
                if isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"):
                    names.add(node.attr)
            elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                names.add(node.id)
            elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
                names.add(node.target.id)
    return {n for n in names if n.startswith("_")}


def dependency_names(tree: ast.AST) -> set[str]:
    """The names a module binds by importing a dependency (``import numba``, ``from numba
    import njit``, ...)."""
    bound = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] in DEPENDENCIES:
                    bound.add((a.asname or a.name).split(".")[0])
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in DEPENDENCIES:
            bound.update(a.asname or a.name for a in node.names)
    return bound


def root(node: ast.AST) -> str | None:
    while isinstance(node, ast.Attribute | ast.Call | ast.Subscript):
        node = node.value if not isinstance(node, ast.Call) else node.func
    return node.id if isinstance(node, ast.Name) else None


def test_dependencies_are_used_through_their_public_api():
    """No private attribute of another package is read, no private module or name is
    imported, no attribute of a dependency is assigned (no monkey-patching, no process-wide
    setting), and no private keyword is passed to a dependency but the one allowed."""
    own = own_private_names()
    problems = []
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        deps = dependency_names(tree)
        where = path.relative_to(SRC)
        for node in ast.walk(tree):
            line = getattr(node, "lineno", 0)
            if isinstance(node, ast.Attribute):
                private = node.attr.startswith("_") and not node.attr.startswith("__")
                if private and node.attr not in own:
                    problems.append(f"{where}:{line}: reads {node.attr}")
                if isinstance(node.ctx, ast.Store) and root(node) in deps:
                    problems.append(f"{where}:{line}: assigns {ast.unparse(node)}")
            elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in (
                DEPENDENCIES
            ):
                parts = (node.module or "").split(".") + [a.name for a in node.names]
                if any(p.startswith("_") for p in parts):
                    problems.append(f"{where}:{line}: imports {ast.unparse(node)}")
            elif isinstance(node, ast.Call):
                if isinstance(node.func, ast.Name) and node.func.id == "setattr":
                    target = ast.unparse(node.args[0]) if node.args else ""
                    if not (str(where).endswith(CONFIG_SETTER) and target == "numba.config"):
                        problems.append(f"{where}:{line}: setattr({target}, ...)")
                if isinstance(node.func, ast.Attribute) and node.func.attr == "set_option":
                    problems.append(f"{where}:{line}: sets an LLVM option")
                if root(node.func) in deps:
                    for kw in node.keywords:
                        if kw.arg and kw.arg.startswith("_") and kw.arg not in PRIVATE_OPTIONS:
                            problems.append(f"{where}:{line}: passes {kw.arg}")
    assert not problems, "\n".join(problems)


def test_the_package_compiles_through_its_own_decorators():
    """Every Numba function of the package is made by ``compile.jit`` (so that its cached
    code is checked against the package's sources, ``compile.cache``)."""
    problems = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path == PACKAGE / "compile" / "jit.py":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module == "numba":
                bad = {a.name for a in node.names} & {"njit", "jit", "generated_jit"}
                if bad:
                    problems.append(f"{path.relative_to(SRC)}: from numba import {bad}")
            elif (
                isinstance(node, ast.Attribute)
                and node.attr in ("njit", "jit")
                and isinstance(node.value, ast.Name)
                and node.value.id == "numba"
            ):
                problems.append(f"{path.relative_to(SRC)}:{node.lineno}: numba.{node.attr}")
    assert not problems, "\n".join(problems)


USER = r"""
import json, sys
import numpy as np
if sys.argv[1] != "bare":
    import importlib, pkgutil
    import uavintercept
    for info in pkgutil.walk_packages(uavintercept.__path__, "uavintercept."):
        if ".cli" in info.name or info.name.endswith("__main__"):
            continue
        try:
            importlib.import_module(info.name)
        except ImportError as err:  # an extra that is not installed
            print("skipped", info.name, err, file=sys.stderr)
    if sys.argv[1] == "played":
        from uavintercept import load_scenario, simulate
        simulate(load_scenario("seed-fig8").replace(t_max_s=60.0), episodes=2)
        simulate(load_scenario("seed-fig8").replace(t_max_s=60.0), episodes=2, fuse=False)
import numba

@numba.njit
def user(x, y):
    s = 0.0
    for i in range(x.shape[0]):
        s += x[i] * y[i] + np.sqrt(abs(x[i]))
    return s

user(np.ones(8), np.ones(8))
sig = user.signatures[0]
config = {k: repr(getattr(numba.config, k)) for k in dir(numba.config) if k.isupper()}
print(json.dumps({
    "config": config,
    "asm": user.inspect_asm(sig),
    "llvm": user.inspect_llvm(sig),
    "numpy": [np.geterr(), np.get_printoptions()["precision"], np.get_printoptions()["threshold"]],
    "threading_layer_env": numba.config.THREADING_LAYER,
}))
"""


def user_compiles(mode: str) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    done = subprocess.run(
        [sys.executable, "-c", USER, mode], env=env, capture_output=True, text=True, timeout=900
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.splitlines()[-1])


def unique_ids_out(code: str) -> str:
    """Compiled code without the per-process counter Numba puts in every mangled name (the
    ``v58`` of ``...4userB3v58B38...``): the n-th compilation of the process."""
    return re.sub(r"B\d+v\d+(?=B\d)", "Bv", code)


def assert_same(bare: dict, with_package: dict) -> None:
    changed = {k: (v, with_package["config"].get(k)) for k, v in bare["config"].items()
               if with_package["config"].get(k) != v}  # fmt: skip
    assert not changed, f"numba.config changed: {changed}"
    assert bare["numpy"] == with_package["numpy"]
    for what in ("llvm", "asm"):
        mine, theirs = unique_ids_out(bare[what]), unique_ids_out(with_package[what])
        assert mine == theirs, f"a user's function compiles to other code ({what})"


def test_importing_the_package_changes_nothing_a_user_compiles():
    """A user's ``@numba.njit`` function compiled after importing every module of the
    package has the settings and the generated code it has in a process without it."""
    assert_same(user_compiles("bare"), user_compiles("imported"))


@pytest.mark.slow
def test_playing_the_game_changes_nothing_a_user_compiles():
    """The same after the package has compiled and played games, fused and in the loop
    (settings applied while the package compiles would show here)."""
    assert_same(user_compiles("bare"), user_compiles("played"))


SETTINGS_SEEN = r"""
import json, numba
from numba.core import event
from uavintercept.rules.motion import turn_toward
from uavintercept.rules.primitives import cross2

seen = {}
class Seen(event.Listener):
    def on_start(self, ev):
        f = ev.data["dispatcher"].py_func
        seen[f.__qualname__] = [int(numba.config.OPT), int(numba.config.LOOP_VECTORIZE)]
    def on_end(self, ev):
        pass
event.register("numba:compile", Seen())

@numba.njit
def user(x):
    return cross2(x, 1.0, 2.0, 3.0)

user(1.0)  # a user's compilation, which compiles a package function on the way
turn_toward(0.0, 1.0, 0.5)  # the package's, which compiles wrap_angle on the way
print(json.dumps(seen))
"""


def test_the_package_compiles_with_its_settings_and_only_then(tmp_path):
    """While the package compiles (and what it compiles on the way), LLVM's level 1 without
    the loop vectorizer (compile.settings); while a user's function compiles, the process's
    own settings, also for a package function it calls."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["NUMBA_CACHE_DIR"] = str(tmp_path)  # (empty: everything is compiled)
    done = subprocess.run([sys.executable, "-c", SETTINGS_SEEN], env=env, capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    seen = json.loads(done.stdout.splitlines()[-1])
    assert seen["wrap_angle"] == [1, 0]  # inside the package's compilation of turn_toward
    assert seen["cross2"] == [3, 1]  # inside the user's
    assert seen["user"] == [3, 1]
