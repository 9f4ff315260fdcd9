"""Layering, by static analysis of every import statement (``ast``; imports inside functions
included) of the packages ``ride_env`` and ``agents``:

* ``ride_env`` never imports ``agents`` (the agents register their ``ride-env`` commands
  through the ``ride_env.commands`` entry point);
* ``ride_env.sim`` imports neither the frequency-domain analysis (``ride_env.analysis``,
  ``ride_env.frequency``) nor the studies, directly or through other modules (the
  time- against frequency-domain regression suite lives outside it, in
  ``ride_env.spectral_check``);
* the model, analysis, simulator and studies never import gymnasium, matplotlib or torch,
  and work with those packages missing;
* no import cycle among the modules: neither among the module-level imports nor with the
  deferred ones (inside functions, ``if TYPE_CHECKING:`` blocks) added.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
PKG = ROOT / "ride_env"
CORE = [*PKG.glob("*.py"), *(PKG / "sim").glob("*.py"), *(PKG / "studies").glob("*.py")]
FORBIDDEN = ("gymnasium", "matplotlib", "torch", "stable_baselines3")
#: What ride_env.sim must not reach.
FREQUENCY_DOMAIN = ("ride_env.analysis", "ride_env.frequency", "ride_env.studies")


# --------------------------------------------------------------------------- the graph


@dataclass(frozen=True)
class Import:
    """One imported module of one importing module."""

    source: str  # the importing module
    target: str  # the imported module (``from a import b``: a.b if that is a module)
    line: int
    module_level: bool  # False: inside a function or an ``if TYPE_CHECKING:`` block


#: Import name of each package folder (pyproject.toml's package-dir: the repository's
#: agents/ folder is the package ride_env_agents).
IMPORT_NAMES = {"ride_env": "ride_env", "agents": "ride_env_agents"}


def module_name(path: Path, root: Path = ROOT) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    parts[0] = IMPORT_NAMES.get(parts[0], parts[0])
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules(packages: Iterable[str] = ("ride_env", "agents"), root: Path = ROOT
             ) -> dict[str, Path]:
    return {module_name(p, root): p for pkg in packages
            for p in sorted((root / pkg).rglob("*.py"))}


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def imports_of(source: str, text: str, known: Iterable[str] = (), is_package: bool = False
               ) -> list[Import]:
    """Every import in a module's source text, resolved to module names.

    ``known``: the modules of the project (``from pkg import name`` is an import of
    ``pkg.name`` when that is a module, else of ``pkg``); relative imports are resolved
    against ``source`` (a package when ``is_package``).
    """
    known = set(known)
    out: list[Import] = []
    package = source if is_package else source.rpartition(".")[0]

    def visit(node: ast.AST, top: bool) -> None:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            top = False
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.body:
                visit(child, False)
            for child in node.orelse:
                visit(child, top)
            return
        if isinstance(node, ast.Import):
            out.extend(Import(source, a.name, node.lineno, top) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                mod = ".".join([*base, *([node.module] if node.module else [])])
            else:
                mod = node.module or ""
            for a in node.names:
                sub = f"{mod}.{a.name}"
                out.append(Import(source, sub if sub in known else mod, node.lineno, top))
        for child in ast.iter_child_nodes(node):
            visit(child, top)

    visit(ast.parse(text), True)
    return out


def project_imports(packages: Iterable[str] = ("ride_env", "agents")) -> list[Import]:
    mods = _modules(packages)
    out: list[Import] = []
    for name, path in mods.items():
        out += imports_of(name, path.read_text(encoding="utf-8"), mods,
                          path.name == "__init__.py")
    return out


def _within(module: str, prefixes: Iterable[str]) -> bool:
    return any(module == p or module.startswith(p + ".") for p in prefixes)


def find_cycle(edges: Mapping[str, Iterable[str]]) -> list[str] | None:
    """One cycle of a directed graph (``[a, b, …, a]``), or None (iterative DFS)."""
    graph = {k: sorted(set(v)) for k, v in edges.items()}
    state: dict[str, int] = {}  # 1: on the stack, 2: done
    for start in sorted(graph):
        if state.get(start):
            continue
        stack: list[tuple[str, int]] = [(start, 0)]
        path = [start]
        state[start] = 1
        while stack:
            node, i = stack[-1]
            succ = graph.get(node, [])
            if i < len(succ):
                stack[-1] = (node, i + 1)
                nxt = succ[i]
                if state.get(nxt) == 1:
                    return [*path[path.index(nxt):], nxt]
                if not state.get(nxt):
                    state[nxt] = 1
                    stack.append((nxt, 0))
                    path.append(nxt)
            else:
                state[node] = 2
                stack.pop()
                path.pop()
    return None


def reachable(edges: Mapping[str, Iterable[str]], start: str) -> dict[str, str]:
    """Every module reachable from ``start``: module -> the module that imports it."""
    seen: dict[str, str] = {}
    todo = [start]
    while todo:
        node = todo.pop()
        for nxt in edges.get(node, ()):
            if nxt not in seen and nxt != start:
                seen[nxt] = node
                todo.append(nxt)
    return seen


def _graph(imps: Iterable[Import], modules: Iterable[str], deferred: bool = False
           ) -> dict[str, set[str]]:
    """The import graph among ``modules`` (``deferred``: with the imports in functions and
    ``TYPE_CHECKING`` blocks)."""
    mods = set(modules)
    g: dict[str, set[str]] = {m: set() for m in mods}
    for i in imps:
        if (deferred or i.module_level) and i.target in mods and i.target != i.source:
            g[i.source].add(i.target)
    return g


# --------------------------------------------------------------------------- the helpers


def test_the_helpers_find_cycles_and_violations():
    assert find_cycle({"a": ["b"], "b": ["c"], "c": []}) is None
    assert find_cycle({"a": ["b"], "b": ["c"], "c": ["a"], "d": ["a"]}) == ["a", "b", "c", "a"]
    assert find_cycle({"x": ["x"]}) == ["x", "x"]
    assert find_cycle({"a": ["b", "c"], "b": ["d"], "c": ["d"], "d": []}) is None
    known = {"p", "p.a", "p.b", "p.sub", "p.sub.c", "q"}
    src = """
import q
from p import a, CONSTANT
from . import b
from .sub import c
from typing import TYPE_CHECKING
if TYPE_CHECKING:
    from q import Thing
def f():
    from ride_env_agents.x import y
"""
    imps = imports_of("p.m", src, known)
    got = {(i.target, i.module_level) for i in imps}
    assert got == {("q", True), ("p.a", True), ("p", True), ("p.b", True), ("p.sub.c", True),
                   ("typing", True), ("q", False), ("ride_env_agents.x", False)}
    # the cycle of a synthetic module graph is found (module-level imports only)
    imps = [*imports_of("p.a", "from p import b", known),
            *imports_of("p.b", "import p.a", known),
            *imports_of("p.sub", "def f():\n    import p.a", known, is_package=True)]
    assert find_cycle(_graph(imps, known)) == ["p.a", "p.b", "p.a"]
    assert reachable(_graph(imps, known), "p.b") == {"p.a": "p.b"}


# --------------------------------------------------------------------------- the rules


@pytest.fixture(scope="module")
def imports() -> list[Import]:
    imps = project_imports()
    assert len(_modules()) > 55 and len({i.source for i in imps}) > 50  # all were read
    return imps


def test_ride_env_never_imports_agents(imports):
    bad = [i for i in imports if _within(i.source, ["ride_env"]) and _within(
        i.target, ["ride_env_agents", "agents"])]
    assert not bad, "\n".join(f"{i.source}:{i.line} imports {i.target}" for i in bad)


def test_sim_does_not_import_the_frequency_domain(imports):
    mods = _modules()
    sim = [m for m in mods if _within(m, ["ride_env.sim"])]
    assert "ride_env.sim.simulator" in sim
    bad = [i for i in imports if i.source in sim and _within(i.target, FREQUENCY_DOMAIN)]
    assert not bad, "\n".join(f"{i.source}:{i.line} imports {i.target}" for i in bad)
    # nor through another module (module-level imports, as resolved)
    graph = _graph(imports, mods)
    for m in sim:
        via = reachable(graph, m)
        hit = sorted(t for t in via if _within(t, FREQUENCY_DOMAIN))
        assert not hit, f"{m} reaches {hit[0]} through {via[hit[0]]}"


def test_core_modules_do_not_import_gym_plotting_or_torch(imports):
    core = {module_name(p) for p in CORE} - {"ride_env"}  # the package hook registers the
    assert len(core) > 15                                 # envs (lazily, guarded)
    bad = [i for i in imports if i.source in core and _within(i.target, FORBIDDEN)]
    assert not bad, "\n".join(f"{i.source}:{i.line} imports {i.target}" for i in bad)


def test_no_import_cycles(imports):
    cycle = find_cycle(_graph(imports, _modules()))
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])
    # nor through the deferred imports (ride_env_agents.benchmark <-> .plots used to be one)
    cycle = find_cycle(_graph(imports, _modules(), deferred=True))
    assert cycle is None, "import cycle (with imports in functions): " + " -> ".join(
        cycle or [])


def test_metrics_module_is_neutral(imports):
    bad = [i for i in imports if i.source == "ride_env.metrics"
           and not _within(i.target, ["__future__", "collections", "dataclasses", "typing",
                                      "numpy", "ride_env.iso2631"])]
    assert not bad, bad


def test_physics_runs_with_gymnasium_matplotlib_and_torch_missing():
    code = f"""
import sys

class Block:  # any import of the forbidden packages now fails
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {FORBIDDEN!r}:
            raise ModuleNotFoundError(f"blocked: {{name}}")
        return None

sys.meta_path.insert(0, Block())
import numpy as np
import ride_env
from ride_env import load_config, ride_metrics
from ride_env.sim import Simulator, random_road
from ride_env.studies import sweep
cfg = load_config("nominal")
m = ride_env.build_model(cfg)
assert abs(ride_metrics(cfg).driver_a_v[0] - 0.45) < 0.01
road = random_road(m, "smooth_highway", 2.0, 1e-3, np.random.default_rng(0))
sim = Simulator(m)
sim.reset(road)
sim.simulate(1.0)
sweep(cfg, x="suspension.seat_c_N_s_per_m=800:1200:3")
print("ok", [k for k in sys.modules if k.split(".")[0] in {FORBIDDEN!r}])
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok []"
