"""The import order of CONTRIBUTING.md holds: every box imports only the boxes below it.

The layers are read from the ``<!-- layers -->`` block of CONTRIBUTING.md, so
the document is the rule. Every import counts: module level, inside
functions, ``from ltlreact import x`` (box ``x``), relative imports, and
``importlib.import_module("...")`` with a literal name. ``monitors`` never
imports ltlreact (tests/test_monitor_independence.py); ``proofs`` may use
every box below the CLI.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUTSIDE = ("monitors", "proofs")


@dataclass(frozen=True)
class Layers:
    """Box -> layer number (higher imports lower) and the outside packages each may use."""

    level: dict[str, int]
    outside: dict[str, frozenset[str]]


def read_layers(text: str) -> Layers:
    """Return the layers of the fenced block after ``<!-- layers -->`` (top line = top layer)."""
    m = re.search(r"<!-- layers -->\s*```[a-z]*\n(.*?)```", text, re.S)
    if m is None:
        raise AssertionError("CONTRIBUTING.md has no <!-- layers --> block")
    lines = [ln.strip() for ln in m.group(1).splitlines() if ln.strip()]
    level: dict[str, int] = {}
    outside: dict[str, frozenset[str]] = {}
    for i, line in enumerate(reversed(lines)):
        boxes, _, extra = line.partition("+")
        ext = frozenset(x.strip() for x in extra.split(",") if x.strip())
        for box in (b.strip() for b in boxes.split(",")):
            if not box:
                continue
            if box in level:
                raise AssertionError(f"box {box} appears twice in the layers block")
            level[box] = i
            outside[box] = ext
    return Layers(level, outside)


def _module_name(path: Path, base: Path) -> str:
    parts = list(path.relative_to(base).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _box(module: str) -> str | None:
    """Return the ltlreact box of ``module`` (``ltlreact.planner.x`` -> ``planner``)."""
    parts = module.split(".")
    if parts[0] != "ltlreact":
        return None
    return parts[1] if len(parts) > 1 else "ltlreact"


def imports_of(path: Path, module: str, base: Path) -> list[tuple[int, str]]:
    """Return ``(line, imported module)`` for every import in ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    is_pkg = path.name == "__init__.py"
    out: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            name = node.module or ""
            if node.level:
                pkg = module.split(".") if is_pkg else module.split(".")[:-1]
                pkg = pkg[:len(pkg) - node.level + 1]
                name = ".".join([*pkg, name] if name else pkg)
            for a in node.names:
                sub = f"{name}.{a.name}"
                known = (base / Path(*sub.split("."))).is_dir() or \
                    (base / Path(*sub.split("."))).with_suffix(".py").is_file()
                out.append((node.lineno, sub if known else name))
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(
                node.func, "id", "")) in ("import_module", "__import__") and node.args:
            arg = node.args[0]
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                out.append((node.lineno, arg.value))
    return out


def violations(base: Path, layers: Layers) -> list[str]:
    """Return every import under ``base/ltlreact`` and ``base/proofs`` that breaks ``layers``."""
    bad: list[str] = []
    top = max(layers.level.values())
    for path in sorted((base / "ltlreact").rglob("*.py")):
        module = _module_name(path, base)
        src = _box(module)
        if src not in layers.level:
            bad.append(f"{path.relative_to(base)}: box {src!r} is not in the layers block")
            continue
        for line, target in imports_of(path, module, base):
            head = target.split(".")[0]
            where = f"{path.relative_to(base)}:{line} imports {target}"
            if head in OUTSIDE:
                if head not in layers.outside[src]:
                    bad.append(f"{where}: box {src} may not import {head}")
                continue
            dst = _box(target)
            if dst is None or dst == src:
                continue
            if dst not in layers.level:
                bad.append(f"{where}: box {dst!r} is not in the layers block")
            elif layers.level[dst] >= layers.level[src]:
                bad.append(f"{where}: {src} (layer {layers.level[src]}) may only import "
                           f"boxes below it, and {dst} is layer {layers.level[dst]}")
    for path in sorted((base / "proofs").rglob("*.py")):
        module = _module_name(path, base)
        for line, target in imports_of(path, module, base):
            dst = _box(target)
            if dst is not None and layers.level.get(dst, top) >= top:
                bad.append(f"{path.relative_to(base)}:{line} imports {target}: proofs may "
                           "use every box below the CLI")
    return bad


def _layers() -> Layers:
    return read_layers((ROOT / "CONTRIBUTING.md").read_text(encoding="utf-8"))


def test_every_import_follows_the_layers_of_contributing() -> None:
    assert violations(ROOT, _layers()) == []


def test_every_package_and_module_of_ltlreact_has_a_layer() -> None:
    layers = _layers()
    boxes = {_box(_module_name(p, ROOT)) for p in (ROOT / "ltlreact").rglob("*.py")}
    assert boxes <= set(layers.level), sorted(boxes - set(layers.level))
    assert {"errors", "logic", "spec", "planner", "problem", "manager", "sim",
            "cli"} <= boxes


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
    return tmp_path


LAYERS = read_layers("<!-- layers -->\n```text\ncli + proofs\nplanner\nspec\nerrors\n```\n")


def test_a_back_edge_inside_a_function_is_reported(tmp_path: Path) -> None:
    base = _tree(tmp_path, {
        "ltlreact/__init__.py": "", "ltlreact/errors.py": "",
        "ltlreact/planner/__init__.py": "from ltlreact.errors import x\n",
        "ltlreact/spec/__init__.py": "def f():\n    from ltlreact.planner import plan\n",
        "proofs/__init__.py": ""})
    layers = read_layers("<!-- layers -->\n```\ncli\nplanner\nspec\nerrors, ltlreact\n```\n")
    got = violations(base, layers)
    assert len(got) == 1 and "spec/__init__.py:2 imports ltlreact.planner" in got[0]


def test_from_package_import_submodule_and_relative_and_importlib_are_seen(
        tmp_path: Path) -> None:
    base = _tree(tmp_path, {
        "ltlreact/__init__.py": "", "ltlreact/errors.py": "",
        "ltlreact/planner/__init__.py": "",
        "ltlreact/spec/__init__.py": "from ltlreact import planner\n",
        "ltlreact/spec/a.py": "from ..planner import b\n",
        "ltlreact/spec/c.py": "import importlib\nimportlib.import_module('ltlreact.planner')\n",
        "ltlreact/errors2.py": "import proofs\n",
        "proofs/__init__.py": "from ltlreact.cli import main\n"})
    layers = read_layers("<!-- layers -->\n```\ncli\nplanner\nspec\n"
                         "errors, errors2, ltlreact\n```\n")
    got = "\n".join(violations(base, layers))
    for where in ("spec/__init__.py:1", "spec/a.py:1", "spec/c.py:2",
                  "errors2.py:1 imports proofs", "proofs/__init__.py:1"):
        assert where in got, (where, got)
    assert LAYERS.level == {"errors": 0, "spec": 1, "planner": 2, "cli": 3}
    assert LAYERS.outside["cli"] == {"proofs"}


def test_every_package_says_what_it_holds_and_may_import() -> None:
    missing = []
    for init in sorted((ROOT / "ltlreact").rglob("__init__.py")):
        doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8"))) or ""
        if len(doc.splitlines()) < 3 or "import" not in doc.lower():
            missing.append(str(init.relative_to(ROOT)))
    assert missing == []


def test_spot_is_imported_by_the_one_adapter_only() -> None:
    users = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "ltlreact").rglob("*.py")
                   if any(t == "spot" or t.startswith("spot.")
                          for _, t in imports_of(p, _module_name(p, ROOT), ROOT)))
    assert users == ["ltlreact/logic/spot_adapter.py"]
