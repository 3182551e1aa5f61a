"""The package's layout: subpackages that follow the data flow, a few shared modules at the top,
and an import graph without cycles (module-level and function-level imports alike)."""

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
    assert "rot.ot.core" in graph["rot.ot"] and "rot.ot.cpu_sinkhorn" in graph["rot.ot.core"]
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


def test_the_layout_shows_the_flow():
    # env -> episode -> rewarder -> replay -> agent, and demos -> BC -> checkpoint -> ROT: each
    # stage a subpackage; at the top only what every stage shares
    packages = {p.name for p in ROOT.iterdir() if (p / "__init__.py").is_file()}
    assert packages == {
        "agents",
        "analysis",
        "data",
        "envs",
        "launch",
        "ot",
        "rewarders",
        "training",
    }
    shared = {p.stem for p in ROOT.glob("*.py")} - {"__init__"}
    assert shared == {
        "config_check", "errors", "locks", "obs_spec", "paths", "run_settings", "schedules",
        "schemas", "settings", "utils",
    }  # fmt: skip
    graph = _imports()
    # the OT core and the data (but collection, which rolls out a trained policy) know nothing of
    # training; analysis reads results (the eval schedule defines the score) and never trains
    rollouts = {"rot.data.collect", "rot.data.particle_trajectories"}
    for module, deps in graph.items():
        if module.startswith(("rot.data", "rot.ot")) and module not in rollouts:
            assert not any(d.startswith(("rot.training", "rot.launch")) for d in deps), module
        if module.startswith("rot.analysis"):
            trains = (
                "rot.agents",
                "rot.rewarders",
                "rot.envs",
                "rot.launch",
                "rot.training.trainer",
            )
            assert not any(d.startswith(trains) for d in deps), module
