"""The package's layers: imports run one way, no module imports another in a cycle, ROS only in nodes."""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "scara_cpa_ros"

# Lowest first: a module may import from its own part and from the parts before it, never after.
LAYERS = [
    "errors", "fields", "frames", "stamps", "status", "parameters", "files", "config", "paper", "topics",
    "model", "units", "robot", "urdf", "data", "sequencing", "identification", "planning", "verification", "drift",
    "checks", "sim", "emscon",
    "bag", "registry", "report", "graph", "nodes", "cli",
]  # fmt: skip
ROS_PACKAGES = {"rclpy", "builtin_interfaces", "std_msgs", "sensor_msgs", "geometry_msgs", "diagnostic_msgs",
                "std_srvs", "visualization_msgs", "trajectory_msgs"}  # fmt: skip


def _modules() -> dict[str, Path]:
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return modules


def _imports(path: Path, modules: dict[str, Path]) -> tuple[set[str], set[str]]:
    """The package's modules that a file imports (function-level imports included; `from a.b import c`
    imports the module a.b.c where there is one, and a.b), and the other packages it imports."""
    ours, others = set(), set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names = [f"{node.module}.{alias.name}" for alias in node.names] + [node.module]
        else:
            continue
        for name in names:
            if name.split(".")[0] != "scara_cpa_ros":
                others.add(name.split(".")[0])
            elif name in modules and name != "scara_cpa_ros":  # the root runs before any of its modules
                ours.add(name)
    return ours, others


def _graph() -> dict[str, set[str]]:
    """Module -> the modules importing it runs: those it names, and the __init__ of each package they
    are in (but the root package's and its own packages', which are being imported already)."""
    modules = _modules()
    graph = {}
    for module, path in modules.items():
        imported = _imports(path, modules)[0]
        own = {".".join(module.split(".")[:k]) for k in range(1, module.count(".") + 2)}
        for name in list(imported):
            parts = name.split(".")
            imported |= {".".join(parts[:k]) for k in range(2, len(parts))} - own
        graph[module] = imported - {module}
    return graph


def _part(module: str) -> str:
    return module.split(".")[1] if "." in module else "scara_cpa_ros"


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(module: str) -> None:
        index[module] = low[module] = len(index)
        stack.append(module)
        on_stack.add(module)
        for imported in graph.get(module, ()):
            if imported not in index:
                visit(imported)
                low[module] = min(low[module], low[imported])
            elif imported in on_stack:
                low[module] = min(low[module], index[imported])
        if low[module] == index[module]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == module:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for module in sorted(graph):
        if module not in index:
            visit(module)
    return found


def test_no_module_imports_another_in_a_cycle():
    assert _cycles(_graph()) == []


def test_imports_run_down_the_layers():
    wrong = []
    for module, imports in _graph().items():
        part = _part(module)
        if part == "scara_cpa_ros":
            continue  # the package's own __init__ re-exports the public API
        for imported in imports:
            if LAYERS.index(_part(imported)) > LAYERS.index(part):
                wrong.append(f"{module} imports {imported}")
    assert wrong == []


def test_every_part_is_in_a_layer():
    assert {_part(m) for m in _modules()} - {"scara_cpa_ros"} == set(LAYERS)


def test_only_the_nodes_and_the_graph_commands_use_ros():
    modules = _modules()
    users = {module for module, path in modules.items() if _imports(path, modules)[1] & ROS_PACKAGES}
    assert {_part(m) for m in users} == {"nodes", "cli"}
    assert {m for m in users if _part(m) == "cli"} == {"scara_cpa_ros.cli.campaign_session"}


def test_the_cycle_finder_finds_cycles():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_the_package_s_public_api_is_every_name_it_lists():
    import scara_cpa_ros

    assert set(scara_cpa_ros.__all__) == set(scara_cpa_ros._PUBLIC)
    assert all(getattr(scara_cpa_ros, name) is not None for name in scara_cpa_ros.__all__)


def test_mypy_s_strict_flags_cover_every_module_but_the_nodes_and_the_command_line():
    config = tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())
    strict = next(o["module"] for o in config["tool"]["mypy"]["overrides"] if o.get("disallow_untyped_defs"))

    def covered(module: str) -> bool:
        # mypy's pattern a.* matches a and every module below it
        return any(module == p or (p.endswith(".*") and (module + ".").startswith(p[:-1])) for p in strict)

    plain = [m for m in _modules() if m.split(".")[1:2] not in (["nodes"], ["cli"])]
    assert [m for m in plain if not covered(m)] == []
