"""The package's import graph has no cycles (module-level and function-level imports alike)."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "rot"


def _imports() -> dict[str, set[str]]:
    graph = {}
    for path in ROOT.rglob("*.py"):
        name = ".".join(("rot", *path.relative_to(ROOT).with_suffix("").parts))
        name = name.removesuffix(".__init__")
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("rot"):
                deps.add(node.module)
                deps |= {f"{node.module}.{a.name}" for a in node.names}  # a submodule import
            elif isinstance(node, ast.Import):
                deps |= {a.name for a in node.names if a.name.startswith("rot")}
        graph[name] = deps
    return {m: {d for d in deps if d in graph and d != m} for m, deps in graph.items()}


def test_no_import_cycles():
    graph = _imports()
    assert "rot.ot" in graph and "rot.sinkhorn_cpu" in graph["rot.ot"]
    # a package importing its own modules (rot.agents -> rot.agents.ddpg) is not a cycle
    # unless the module imports the package back
    state: dict[str, int] = {}
    cycles = []

    def visit(node, stack):
        state[node] = 1
        for dep in sorted(graph[node]):
            if state.get(dep) == 1:
                cycles.append(stack[stack.index(dep) :] + [dep])
            elif dep not in state:
                visit(dep, stack + [dep])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert not cycles, f"import cycles: {cycles}"
