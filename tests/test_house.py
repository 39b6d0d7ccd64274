"""The shape of the code: every module in a room, dependencies pointing one
way between rooms (the leaves, synth and bench, imported by no production
code), no import circle, one module for OpenImageIO, and no file a reader
cannot take in at one sitting."""

import ast
import os

from conftest import ROOT

PACKAGE = os.path.join(ROOT, "builder", "relume")
MAX_LINES = 450


def modules():
    """{dotted name: path} of every module of the package."""
    out = {}
    for folder, _, files in os.walk(PACKAGE):
        for name in files:
            if name.endswith(".py"):
                path = os.path.join(folder, name)
                parts = os.path.relpath(path, os.path.dirname(PACKAGE))[:-3].split(os.sep)
                out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def imports(name, path, known):
    """The package modules that module ``name`` imports, anywhere in it (inside functions too)."""
    package = name if path.endswith("__init__.py") else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(open(path, encoding="utf-8").read())):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parent + ([node.module] if node.module else []))
            for alias in node.names:
                candidate = f"{base}.{alias.name}"
                found.add(candidate if candidate in known else base)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
    return {m for m in found if m in known and m != name}


def graph():
    known = modules()
    return {name: imports(name, path, known) for name, path in known.items()}


def cycle(edges):
    """One import circle as a list of modules, or None."""
    state = {}

    def visit(node, trail):
        state[node] = "open"
        for nxt in sorted(edges[node]):
            if state.get(nxt) == "open":
                return trail[trail.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt, trail + [nxt])
                if found:
                    return found
        state[node] = "done"
        return None

    for start in sorted(edges):
        if start not in state:
            found = visit(start, [start])
            if found:
                return found
    return None


def test_the_cycle_finder_finds_one():
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_no_import_circle_in_the_package():
    found = cycle(graph())
    assert found is None, " -> ".join(found)


# Rooms, lowest first: a module imports its own room and lower ones only.
RANKS = {"core": 0, "fit": 1, "capture": 2, "face": 2, "formats": 3, "make": 4, "site": 5}
LEAVES = ("synth", "bench")  # nothing in production imports them
TOP = ("relume", "relume.cli", "relume.commands", "relume.__main__")  # the command line sits over everything


def room(module):
    parts = module.split(".")
    return parts[1] if len(parts) >= 2 and module not in TOP else None


def test_every_module_lives_in_a_room():
    loose = sorted(m for m in modules() if room(m) is None and m not in TOP)
    assert not loose, loose
    assert set(room(m) for m in modules() if room(m)) == set(RANKS) | set(LEAVES)


def test_dependencies_point_one_way_between_rooms():
    wrong = []
    for name, deps in graph().items():
        here = room(name)
        for dep in deps:
            there = room(dep)
            if name in TOP or here == there or there is None:
                continue
            if there in LEAVES:
                allowed = here in LEAVES or name == "relume.site.demo"  # the demo is made of synthetic coins
            elif here in LEAVES:
                allowed = True
            else:
                allowed = RANKS[there] < RANKS[here]
            if not allowed:
                wrong.append(f"{name} imports {dep}")
    assert not wrong, wrong


def test_openimageio_is_imported_by_one_module():
    users = sorted(name for name, path in modules().items()
                   if "OpenImageIO" in {a.name for n in ast.walk(ast.parse(open(path).read()))
                                        if isinstance(n, ast.Import) for a in n.names})
    assert users == ["relume.core.imageio"]


def test_no_file_is_longer_than_a_sitting():
    long = []
    for top in ("builder", "web", "tests"):
        for folder, dirs, files in os.walk(os.path.join(ROOT, top)):
            dirs[:] = [d for d in dirs if d not in ("node_modules", "__pycache__", "vectors", "fixtures")]
            for name in files:
                if name.endswith((".py", ".js", ".mjs")):
                    path = os.path.join(folder, name)
                    count = sum(1 for _ in open(path, encoding="utf-8"))
                    if count > MAX_LINES:
                        long.append(f"{os.path.relpath(path, ROOT)}: {count} lines")
    assert not long, long
