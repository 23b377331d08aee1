"""The package layout: stages as folders, imports that only run down, entry points by name."""

from __future__ import annotations

import ast
import importlib
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "vc10"

# What each stage may import from vc10 (besides itself and vc10.errors).
ALLOWED: dict[str, set[str]] = {
    "exercise": set(),
    "core": {"exercise"},
    "compare": {"exercise", "core"},
    "browser": {"exercise", "core"},
    "grading": {"exercise", "core", "compare", "browser"},
    "study": {"exercise", "core", "compare", "browser", "grading"},
}


def _vc10_imports(path: Path) -> list[tuple[str, int]]:
    """Every vc10 module ``path`` imports, at any depth (lazy imports inside functions too)."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "vc10":
                out += [(f"vc10.{a.name}", node.lineno) for a in node.names]
            elif node.module.startswith("vc10."):
                out.append((node.module, node.lineno))
        elif isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names if a.name.startswith("vc10.")]
        elif isinstance(node, ast.ImportFrom) and node.level:
            out.append((f"<relative import, level {node.level}>", node.lineno))
    return out


def test_stages_are_folders_and_imports_run_down():
    stages = sorted(p.name for p in PKG.iterdir() if p.is_dir() and (p / "__init__.py").is_file())
    assert stages == sorted(ALLOWED), stages
    problems = []
    for stage, allowed in ALLOWED.items():
        for path in sorted((PKG / stage).rglob("*.py")):
            for module, line in _vc10_imports(path):
                parts = module.split(".")
                if module.startswith("<"):
                    problems.append(f"{path.relative_to(ROOT)}:{line}: {module} (use absolute imports)")
                elif len(parts) > 1 and parts[1] not in {stage, "errors", "__version__"} | allowed:
                    problems.append(f"{path.relative_to(ROOT)}:{line}: {stage} imports {module}")
    assert not problems, "\n".join(problems)


def test_top_level_holds_only_the_package_face():
    flat = sorted(p.name for p in PKG.glob("*.py"))
    assert flat == ["__init__.py", "cli.py", "errors.py"], flat


def _named_modules() -> list[str]:
    """Modules named as strings: entry points, `-m` commands, what warm children import first."""
    names = set()
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    names |= set(re.findall(r'^vc10 = "([\w.]+)(?::\w+)?"', pyproject, re.MULTILINE))
    for path in [*PKG.rglob("*.py"), *(p for p in (ROOT / "scripts" / "gradescope").iterdir() if p.is_file())]:
        text = path.read_text(encoding="utf-8")
        names |= set(re.findall(r'"-m",\s*"(vc10[\w.]*)"', text))
        names |= set(re.findall(r"python\d?\s+-m\s+(vc10[\w.]*)", text))
        names |= set(re.findall(r"^from (vc10[\w.]*) import", text, re.MULTILINE)) if path.suffix != ".py" else set()
        for group in re.findall(r"^GRADER_MODULES = \(([^)]*)\)", text, re.MULTILINE):
            names |= set(re.findall(r'"(vc10[\w.]*)"', group))
    return sorted(names)


def test_modules_named_as_strings_exist():
    names = _named_modules()
    # the plugin, the CLI, the sandbox child, what warm children import first, the Gradescope check
    for expected in (
        "vc10.compare.pytest_plugin",
        "vc10.cli",
        "vc10.grading.sandbox",
        "vc10.grading.grader",
        "vc10.grading.probes.explain",
        "vc10.grading",
    ):
        assert expected in names, names
    for name in names:
        importlib.import_module(name)


def test_dash_m_entry_points_run(tmp_path):
    r = subprocess.run([sys.executable, "-m", "vc10.cli", "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "usage" in r.stdout, r.stdout + r.stderr
    # the sandbox child, as the grader starts it cold: a request it cannot read still gets a result
    req = tmp_path / "request.json"
    req.write_text("{not json", encoding="utf-8")
    r = subprocess.run(
        [sys.executable, "-m", "vc10.grading.sandbox", str(req)], capture_output=True, text=True, timeout=120
    )
    assert "No module named" not in r.stderr, r.stderr


# Paths that are not the repository's: a submission's layout, a user project's reference folder,
# the installed package's data folders.
ELSEWHERE = {"shaders/fragmentShader.js", "tests/references", "vc10/_assets", "vc10/_shaders"}


def test_no_reference_to_files_that_are_not_there():
    """Docs and docstrings name repository paths; each one must exist."""
    pattern = re.compile(r"(?<![\w./-])((?:vc10|scripts|tests|docs|shaders|assets)/[\w./-]*\w)")
    missing = []
    for path in [
        ROOT / "README.md",
        *(ROOT / "docs").glob("*.md"),
        *PKG.rglob("*.py"),
        *(ROOT / "scripts").rglob("*.py"),
    ]:
        for m in pattern.finditer(path.read_text(encoding="utf-8")):
            ref = m.group(1).rstrip(".")
            if any(c in ref for c in "*<>{}") or ref.endswith("/") or ref in ELSEWHERE:
                continue
            if not (ROOT / ref).exists():
                missing.append(f"{path.relative_to(ROOT)}: {ref}")
    assert not missing, "\n".join(sorted(set(missing)))


def test_every_package_ships_in_the_wheel():
    """A sub-package missing from pyproject's ``packages`` imports from the source tree and is
    absent from the wheel (the fresh-install test would then fail every grade)."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "vc10").rglob("__init__.py")}
    assert found <= listed, sorted(found - listed)
