"""The package's layout holds: declarations import nothing of Blender's side, imports point one way, no import
of Blender hides in a function. Read from the source with ast (no Blender needed); that the declarations load
without bpy is tests/test_registry.py's."""

from __future__ import annotations

import ast
import pathlib

from conftest import ROOT

PACKAGES = ("addon", "node_groups")
BLENDER_MODULES = {"bpy", "bmesh", "mathutils", "bpy_extras", "addon_utils", "gpu", "blf"}
# Modules that make up the declarations: the CLI, the registry-driven tests and the panel read them without bpy.
DECLARATIONS = ("addon.registry", "addon.base", "addon.ownership", "addon.recipes", "addon.color", "node_groups.spec")
# What a declaration may not import: the Blender side.
BLENDER_SIDE = ("addon.impl", "addon.applying", "addon.kinds", "addon.shading", "addon.stage", "addon.properties",
                "addon.operators", "addon.ui", "addon.compositor", "node_groups.builder")


def _modules() -> dict[str, pathlib.Path]:
    found = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    found["compat"] = ROOT / "compat.py"
    return found


MODULES = _modules()


def _imports(name: str):
    """(imported module, line, inside a function) for each import in module ``name``, relative ones resolved."""
    path = MODULES[name]
    tree = ast.parse(path.read_text(), str(path))
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    local = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
             for n in ast.walk(f)}
    typing_only = {id(n) for f in ast.walk(tree) if isinstance(f, ast.If) and ast.unparse(f.test) == "TYPE_CHECKING"
                   for n in ast.walk(f)}  # annotations' types: never imported when the module runs
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno, id(node) in local
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                yield node.module, node.lineno, id(node) in local
                continue
            base = package[: len(package) - (node.level - 1)]
            target = ".".join(base + ([node.module] if node.module else []))
            for alias in node.names:
                sub = f"{target}.{alias.name}" if target else alias.name
                yield (sub if sub in MODULES else target), node.lineno, id(node) in local


def _is(module: str, prefixes) -> bool:
    return any(module == p or module.startswith(p + ".") for p in prefixes)


def test_no_import_of_blender_hides_in_a_function():
    hidden = [f"{name}:{line} {module}" for name in MODULES for module, line, local in _imports(name)
              if local and module.split(".")[0] in BLENDER_MODULES]
    assert not hidden, "function-local imports of Blender modules (import them at the top of a bpy module): " + \
        ", ".join(hidden)


def test_declarations_import_nothing_of_blenders_side():
    wrong = [f"{name}:{line} {module}" for name in MODULES if _is(name, DECLARATIONS)
             for module, line, _local in _imports(name)
             if module.split(".")[0] in BLENDER_MODULES or _is(module, BLENDER_SIDE)]
    assert not wrong, ", ".join(wrong)


def test_the_import_graph_has_no_cycles():
    graph = {name: {m for m, _line, _local in _imports(name) if m in MODULES and m != name} for name in MODULES}
    cycles, index, low, stack, on_stack = [], {}, {}, [], set()

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while not component or component[-1] != v:
                component.append(stack.pop())
                on_stack.discard(component[-1])
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    assert not cycles, f"import cycles: {cycles}"

