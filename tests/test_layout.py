"""The package's shape: its modules import each other without a circle, counting imports inside functions too
(those under ``if TYPE_CHECKING`` are for type checkers alone and do not run), and no function outside the typer
commands takes more than 8 parameters (more belong in a typed config); no policy is asked by hasattr what it can
do."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "primalctl"


def import_graph() -> dict[str, set[str]]:
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        tree = ast.parse(path.read_text())
        typing_only = {id(node) for block in ast.walk(tree)
                       if isinstance(block, ast.If) and "TYPE_CHECKING" in ast.unparse(block.test)
                       for node in ast.walk(block)}
        for node in ast.walk(tree):
            if id(node) in typing_only:
                continue
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            graph[name] |= {t for t in targets if t in modules and t != name}
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_finder_finds_a_circle():
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_circle():
    graph = import_graph()
    assert "primalctl.evaluation.runner" in graph["primalctl.evaluation.journal"]  # the graph sees the imports
    assert circles(graph) == []


def parameter_counts() -> dict[str, int]:
    """Parameters per function and method (``self`` and ``cls`` not counted), outside primalctl/commands/."""
    counts = {}
    for path in PACKAGE.rglob("*.py"):
        if "commands" in path.relative_to(PACKAGE).parts:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = node.args
                names = [x.arg for x in (*a.posonlyargs, *a.args, *a.kwonlyargs)]
                names += [x.arg for x in (a.vararg, a.kwarg) if x is not None]
                counts[f"{path.relative_to(PACKAGE.parent)}:{node.name}"] = len(
                    [n for n in names if n not in ("self", "cls")])
    return counts


def test_no_function_takes_more_than_eight_parameters():
    counts = parameter_counts()
    assert counts["primalctl/evaluation/plan.py:policy_for"] == 2  # the counter counts
    assert {name: n for name, n in counts.items() if n > 8} == {}


def capability_probes(root: Path = PACKAGE) -> list[str]:
    """Where the planning, evaluation and models packages ask an object whether it has a member (``hasattr``, or
    ``getattr`` with a default) instead of reading a member its interface declares (``planning.base``)."""
    found = []
    for package in ("planning", "evaluation", "models"):
        for path in (root / package).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                        and (node.func.id == "hasattr" or (node.func.id == "getattr" and len(node.args) == 3))):
                    found.append(f"{path.relative_to(root)}:{node.lineno}")
    return found


def test_policies_declare_their_capabilities(tmp_path):
    (tmp_path / "planning").mkdir()
    (tmp_path / "planning" / "probe.py").write_text("x = getattr(p, 'memory', None)\ny = getattr(p, 'name')\n")
    assert capability_probes(tmp_path) == ["planning/probe.py:1"]  # the finder finds a probe, not a plain getattr
    assert capability_probes() == []
