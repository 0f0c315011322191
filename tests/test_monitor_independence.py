"""The monitor is independent: no module of ``monitors/`` imports ``ltlreact``."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent / "monitors"


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative imports stay inside monitors
                out.add("monitors")
            elif node.module:
                out.add(node.module)
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", "") in (
                "import_module", "__import__") and node.args:
            arg = node.args[0]
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                out.add(arg.value)
    return out


def test_every_module_is_scanned() -> None:
    files = sorted(ROOT.glob("*.py"))
    assert {p.name for p in files} >= {"__init__.py", "__main__.py", "lasso.py", "spot_route.py",
                                       "spec.py", "trace.py", "check.py", "safety.py",
                                       "finite.py", "tableau.py"}


def test_no_module_imports_ltlreact() -> None:
    offenders = {}
    for path in sorted(ROOT.rglob("*.py")):
        bad = {m for m in _imports(path) if m == "ltlreact" or m.startswith("ltlreact.")}
        if bad:
            offenders[path.name] = bad
    assert offenders == {}


def test_the_scanner_sees_imports(tmp_path: Path) -> None:
    probe = tmp_path / "probe.py"
    probe.write_text("import ltlreact.spec\nfrom ltlreact import errors\n"
                     "import importlib\nimportlib.import_module('ltlreact.ts')\n")
    assert _imports(probe) >= {"ltlreact.spec", "ltlreact", "ltlreact.ts"}
