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


def _is_module(name: str) -> bool:
    path = ROOT.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def _vc10_imports(path: Path) -> list[tuple[str, int]]:
    """Every vc10 module ``path`` imports, at any depth (lazy imports inside functions too)."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "vc10":
                out += [(f"vc10.{a.name}", node.lineno) for a in node.names]
            elif node.module.startswith("vc10."):
                # `from vc10.pkg import module` imports that module; `from vc10.mod import name` the module
                subs = [f"{node.module}.{a.name}" for a in node.names]
                subs = [s for s in subs if _is_module(s)]
                out += [(s, node.lineno) for s in subs] or [(node.module, node.lineno)]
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


# Inside vc10/grading, the roles from the bottom up: a module imports its own layer and those
# below it. Named by the part after ``vc10.grading.`` (a sub-package, a module, or one module of a
# sub-package where it belongs lower than its package: Gradescope's results.json format is plain
# data that the rubric's visibilities name).
GRADING_LAYERS: list[set[str]] = [
    {
        "feedback",
        "outcome",
        "options",
        "results",
        "rubric",
        "presets",
        "webgl",
        "webglrules",
        "pagejudge",
        "platforms.gradescope",
        "spreadsheet",
    },  # the record, words, what counts
    {"handin"},  # reading hand-ins: submissions, exports, the regions of a shader and of ex11.js
    {"sandbox"},  # running untrusted code: limits, stopping, the V8 child, the preflight
    {"behaviour"},  # what a region computes, read off a probe's cases
    {"probes"},  # function-level harnesses
    {"workbench"},  # what the tests share
    {"checks"},  # the tests, one module each
    {"grader"},  # the tests combined into a grade
    {"child"},  # the sandboxed child that runs the grader
    {"report"},  # the student's report, from the child's outcome
    {"platforms"},  # one submission to results.json, the Gradescope autograder zip
    {"similarity"},  # who handed in whose code: the task regions compared across a class
    {"classroom"},  # a class: batch, summary and worksheet, overview
    {"commands"},  # the command line
]


def _grading_layer(module: str) -> int | None:
    """The layer of ``vc10.grading.X...`` (None for the package itself)."""
    rest = module.split(".")[2:]
    for n in (2, 1):
        name = ".".join(rest[:n])
        for i, layer in enumerate(GRADING_LAYERS):
            if len(rest) >= n and name in layer:
                return i
    return None


def test_grading_roles_are_layers_and_imports_run_down():
    found = {p.relative_to(PKG / "grading").parts[0].removesuffix(".py") for p in (PKG / "grading").glob("*")}
    found -= {"__init__", "__pycache__"}
    named = {n.split(".")[0] for layer in GRADING_LAYERS for n in layer}
    assert found == named, (sorted(found - named), sorted(named - found))
    problems = []
    for path in sorted((PKG / "grading").rglob("*.py")):
        me = _grading_layer(".".join(path.with_suffix("").relative_to(ROOT).parts))
        for module, line in _vc10_imports(path):
            if module.startswith("vc10.grading."):
                other = _grading_layer(module)
                if me is not None and other is not None and other > me:
                    problems.append(f"{path.relative_to(ROOT)}:{line}: imports {module}, a role above its own")
    assert not problems, "\n".join(problems)


def _result_reads(source: str) -> list[str]:
    """Where ``source`` reads the child's record as a dict: names its file (``"result.json"``),
    or reaches into a variable called ``outcome`` by key (``outcome.get(...)``, ``outcome["..."]``)."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Constant) and node.value == "result.json":
            found.append(f"{node.lineno}: names result.json")
        elif isinstance(node, ast.Attribute) and node.attr in ("get", "setdefault", "items", "keys"):
            if isinstance(node.value, ast.Name) and node.value.id == "outcome":
                found.append(f"{node.lineno}: outcome.{node.attr}")
        elif isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name) and node.value.id == "outcome":
            found.append(f"{node.lineno}: outcome[...]")
    return found


def test_only_the_outcome_module_reads_the_childs_result():
    """``result.json`` is the child's :class:`vc10.grading.outcome.Outcome`: the file is named,
    written and read in vc10.grading.outcome alone, and no other module keys into it as a dict."""
    problems = [
        f"{path.relative_to(ROOT)}:{where}"
        for path in sorted(PKG.rglob("*.py"))
        if path != PKG / "grading" / "outcome.py"
        for where in _result_reads(path.read_text(encoding="utf-8"))
    ]
    assert not problems, "\n".join(problems)


def test_the_result_check_sees_the_reads_it_forbids():
    old = (
        'def f(work, outcome):\n    data = json.loads((work / "result.json").read_text())\n'
        '    return outcome.get("webgl", {}), outcome["tasks"]\n'
    )
    assert sorted(w.split(": ", 1)[1] for w in _result_reads(old)) == [
        "names result.json",
        "outcome.get",
        "outcome[...]",
    ]
    assert _result_reads("def f(outcome):\n    return outcome.webgl.refusals\n") == []


def _import_graph() -> dict[str, set[str]]:
    """vc10's modules and the vc10 modules each imports (at any depth: lazy imports count, and so
    do TYPE_CHECKING ones, which couple the modules all the same)."""
    mods = {".".join(p.with_suffix("").relative_to(ROOT).parts).removesuffix(".__init__"): p for p in PKG.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in mods.items():
        targets = set()
        for module, _ in _vc10_imports(path):
            for candidate in (module, module.rsplit(".", 1)[0]):  # `from pkg import module` names a module too
                if candidate in mods and candidate != name and not name.startswith(candidate + "."):
                    targets.add(candidate)
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("vc10"):
                targets |= {f"{node.module}.{a.name}" for a in node.names if f"{node.module}.{a.name}" in mods}
        graph[name] = targets - {name}
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str]:
    """One import cycle of ``graph`` (empty where there is none): depth-first, three colours."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str]:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                return stack[stack.index(m) :] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        state[n] = 2
        stack.pop()
        return []

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return []


def test_no_import_cycles_anywhere_in_vc10():
    assert _cycle(_import_graph()) == []


def test_the_cycle_finder_finds_a_cycle():
    """The check above can fail: a loop of three, and a module that imports itself through a package."""
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) == []
    graph = _import_graph()
    graph["vc10.grading.workbench"] = graph["vc10.grading.workbench"] | {"vc10.grading.grader"}
    assert _cycle(graph), "a workbench that imports the grader closes a loop"


def test_each_test_imports_the_workbench_and_never_the_grader():
    """A test (``vc10.grading.checks``) is graded through the workbench's public interface alone."""
    from vc10.exercise.lighting import LIGHTING

    graph = _import_graph()
    named = {f"vc10.grading.checks.{t.test}" for t in LIGHTING.tasks} | {"vc10.grading.checks.tangents"}
    checks = {n for n in graph if n.startswith("vc10.grading.checks.")}
    assert named <= checks, named - checks

    def reaches(a: str, b: str) -> bool:
        seen, todo = set(), [a]
        while todo:
            n = todo.pop()
            if n == b:
                return True
            if n not in seen:
                seen.add(n)
                todo += graph[n]
        return False

    for name in sorted(checks):
        assert not reaches(name, "vc10.grading.grader"), f"{name} reaches the grader"
        assert "vc10.grading.workbench" not in graph or not reaches("vc10.grading.workbench", name), name
    for name in sorted(named):
        assert "vc10.grading.workbench" in graph[name], f"{name} does not take the workbench"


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
        names |= set(re.findall(r'^CHILD = "(vc10[\w.]*)"', text, re.MULTILINE))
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
        "vc10.grading.child",
        "vc10.grading.grader",
        "vc10.grading.checks.phong",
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
        [sys.executable, "-m", "vc10.grading.child", str(req)], capture_output=True, text=True, timeout=120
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


# --- size: what a maintainer can read ------------------------------------------------------------

MAX_FUNCTION_LINES = 80
MAX_PARAMETERS = 8  # self and cls not counted
MAX_MODULE_LINES = 450
# Functions still being split by the typed-outcome change (issue 35, the other half): emptied at
# its merge. An entry that is within the limits fails the test below, so the list only shrinks.
SIZE_ALLOWED: set[tuple[str, str]] = set()


def _too_large(path: Path, rel: str) -> tuple[list[str], set[tuple[str, str]]]:
    """What in ``path`` is over the limits (allowed functions left out), and the allowed ones that are."""
    text = path.read_text(encoding="utf-8")
    problems, allowed_over = [], set()
    if text.count("\n") > MAX_MODULE_LINES:
        problems.append(f"{rel}: {text.count(chr(10))} lines (split it by job before {MAX_MODULE_LINES})")
    for node in ast.walk(ast.parse(text)):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        a = node.args
        params = [*a.posonlyargs, *a.args, *a.kwonlyargs, *(p for p in (a.vararg, a.kwarg) if p)]
        count = len([p for p in params if p.arg not in ("self", "cls")])
        lines = (node.end_lineno or node.lineno) - node.lineno + 1
        why = [f"{lines} lines"] if lines > MAX_FUNCTION_LINES else []
        why += [f"{count} parameters"] if count > MAX_PARAMETERS else []
        if why and (rel, node.name) in SIZE_ALLOWED:
            allowed_over.add((rel, node.name))
        elif why:
            problems.append(f"{rel}:{node.lineno}: {node.name}: {', '.join(why)}")
    return problems, allowed_over


def test_functions_and_modules_stay_small():
    """No function in vc10/ over 80 lines or 8 parameters, no module over 450 lines."""
    problems, allowed_over = [], set()
    for path in sorted(PKG.rglob("*.py")):
        found, over = _too_large(path, path.relative_to(ROOT).as_posix())
        problems += found
        allowed_over |= over
    problems += [
        f"{f}: {name} is within the limits now: take it off SIZE_ALLOWED"
        for f, name in sorted(SIZE_ALLOWED - allowed_over)
    ]
    assert not problems, "\n".join(problems)


def test_the_size_check_finds_a_long_function_and_a_long_list(tmp_path):
    body = "".join(f"    x{i} = {i}\n" for i in range(MAX_FUNCTION_LINES))
    wide = ", ".join(f"a{i}" for i in range(MAX_PARAMETERS + 1))
    method = ", ".join(f"b{i}" for i in range(MAX_PARAMETERS))  # and self, which is not counted
    path = tmp_path / "big.py"
    path.write_text(
        f"def long():\n{body}\n\ndef wide({wide}):\n    pass\n\nclass C:\n    def m(self, {method}):\n        pass\n"
    )
    problems, _ = _too_large(path, "big.py")
    assert problems == [
        f"big.py:1: long: {MAX_FUNCTION_LINES + 1} lines",
        f"big.py:{MAX_FUNCTION_LINES + 4}: wide: {MAX_PARAMETERS + 1} parameters",
    ], problems
    path.write_text("x = 1\n" * (MAX_MODULE_LINES + 1))
    assert _too_large(path, "big.py")[0] == [
        f"big.py: {MAX_MODULE_LINES + 1} lines (split it by job before {MAX_MODULE_LINES})"
    ]


# --- imports: every name from its own module ---------------------------------------------------------


def _top_level_names(path: Path) -> tuple[set[str], set[str]]:
    """The names a module defines at its top level, and those it imports from another vc10 module."""
    defined, imported = set(), set()
    todo = list(ast.parse(path.read_text(encoding="utf-8")).body)
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            defined.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            defined |= {n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name)}
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("vc10."):
            imported |= {a.asname or a.name for a in node.names}
        elif isinstance(node, (ast.If, ast.Try)):
            todo += [*node.body, *node.orelse, *(h for h in getattr(node, "handlers", ()) for h in h.body)]
    return defined, imported - defined


def _module_file(name: str) -> Path | None:
    path = ROOT.joinpath(*name.split("."))
    for candidate in (path.with_suffix(".py"), path / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _import_problems(paths: list[Path]) -> list[str]:
    """Imports of a vc10 name through a module that only imports it, or of another module's ``_name``."""
    problems = []
    for path in paths:
        rel = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path.name
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not (isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("vc10.")):
                continue
            source = _module_file(node.module)
            if source is None:
                continue
            _, passed_on = _top_level_names(source)
            for alias in node.names:
                if _module_file(f"{node.module}.{alias.name}"):
                    continue  # a module of a package
                where = f"{rel}:{node.lineno}: {node.module}.{alias.name}"
                if alias.name.startswith("_") and not alias.name.startswith("__"):
                    problems.append(f"{where} is private to its module")
                elif alias.name in passed_on:
                    problems.append(f"{where} is imported there from elsewhere: import it from its own module")
    return problems


def test_names_are_imported_from_their_own_module_and_never_private():
    """No re-export shims (a name imported through a module that only imports it) and no other
    module's private ``_name``; the package face (``vc10/__init__.py``) is the one re-exporter."""
    files = [*PKG.rglob("*.py"), *(ROOT / "scripts").rglob("*.py"), *(ROOT / "tests").glob("*.py")]
    problems = _import_problems(sorted(files))
    assert not problems, "\n".join(problems)


def test_the_import_check_finds_a_shim_and_a_private_name(tmp_path):
    path = tmp_path / "user.py"
    path.write_text("from vc10.compare.metrics import compare, compare_u8\nfrom vc10.core.images import _to_rgba8\n")
    assert _import_problems([path]) == [
        "user.py:1: vc10.compare.metrics.compare_u8 is imported there from elsewhere: import it from its own module",
        "user.py:2: vc10.core.images._to_rgba8 is private to its module",
    ]
