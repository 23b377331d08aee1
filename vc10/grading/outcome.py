"""What one grade came to, as the grading child hands it to the parent: one typed record.

The sandboxed child (:mod:`vc10.grading.child`) writes an :class:`Outcome` to ``result.json``;
the parent (:mod:`vc10.grading.sandbox.process`) reads it back once, or makes one of its own where
the child wrote none (a time-out, a crash, a stop). Everything after that (the page's judge,
results.json, the student's report, a batch's rows) works on these fields; :func:`Outcome.to_json`
and :func:`Outcome.from_json` are the only place the record is a dict.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, fields
from enum import Enum
from pathlib import Path
from typing import Any

from vc10.core.shaders import ShaderSource
from vc10.errors import Diagnostic

RESULT_FILE = "result.json"
"""The child's outcome, in its scratch folder."""
CAUSES_FILE = "causes.json"
"""A batch's record of each hand-in's causes, beside its results.json (:func:`write_causes`)."""


class Status(Enum):
    """How a grade ended, with its exit code and whether the fault is the grader's (never the
    student's score: results.json says so in ``extra_data.graders_fault``, a batch grades it again)."""

    GRADED = ("graded", 0, False)
    TIMEOUT = ("timeout", 0, False)
    CRASH = ("crash", 0, False)
    MEMORY = ("memory", 0, False)
    INPUT = ("input", 2, False)
    INFRASTRUCTURE = ("infrastructure", 3, True)
    ERROR = ("error", 3, True)
    SETUP = ("setup", 3, True)
    STOPPED = ("stopped", 128, True)  # 128 + the signal's number (130 for Ctrl-C, 143 for SIGTERM)

    def __new__(cls, word: str, exit_code: int, graders_fault: bool) -> Status:
        member = object.__new__(cls)
        member._value_ = word
        member.exit_code = exit_code
        member.graders_fault = graders_fault
        return member

    exit_code: int
    graders_fault: bool

    @classmethod
    def named(cls, word: str) -> Status:
        """The status results.json's ``extra_data.status`` names ``word``."""
        for status in cls:
            if status.value == word:
                return status
        raise ValueError(f"no grading status {word!r}")


@dataclass
class WebGLVerdict:
    """What a browser's WebGL 1 makes of the shader, by one judge (vc10's rules in the child, the
    browser's compiler in the parent): ``findings`` are what it refuses and the loops that never
    end, ``notes`` what it compiles but may read otherwise; ``own_findings``: the rules' refusals
    where the browser judged (for the staff), ``alert`` the first line of the page's alert."""

    findings: list[Diagnostic] = field(default_factory=list)
    checks: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    judge: str = ""
    own_findings: list[Diagnostic] | None = None
    alert: str = ""

    @property
    def refusals(self) -> list[Diagnostic]:
        """The findings that stop the page's compile (an endless loop compiles, then hangs)."""
        return [f for f in self.findings if not f.endless]

    @property
    def loops(self) -> list[Diagnostic]:
        """The loops that never end: a browser would hang on them."""
        return [f for f in self.findings if f.endless]


@dataclass(frozen=True)
class Counterexample:
    """One input a test found its region wrong on, in the student's terms: the inputs, what the
    region gave, what the exercise expects (the sentence is :func:`vc10.grading.feedback.counterexample`'s)."""

    inputs: str
    yours: str
    expected: str


DIFFERS = "differs"
"""The kind of a cause that says only that a test differs: its counterexample or its picture says how."""
PAGE_REFUSED = "page refused"
"""The kind of a shader test's cause where the course page cannot compile the shader."""
NOT_GRADED = "not graded"
"""The kind of every test's cause where the grade did not end graded (``not graded:STATUS``)."""


@dataclass(frozen=True)
class Cause:
    """Why a test failed, as a kind the class overview groups by: ``mistake:NAME`` (a mistake of
    the exercise's catalogue), ``behaviour:KIND`` (what the region computes, where no mistake
    explains it) or the verdict's own (``differs``: only a counterexample or the picture says
    how), with its parameters (what tells one such cause from another: a found formula, a
    sampler; never a count, a line or a time, which only its sentence says); ``text`` is the
    sentence feedback made from it."""

    kind: str
    params: dict[str, str] = field(default_factory=dict)
    text: str = ""


@dataclass
class EvidenceRecord:
    """An evidence picture pair as saved by the child (RGBA8 ``.npy`` paths), for the report."""

    label: str
    kind: str  # "render": a crop at ``box`` of the frames; "sphere": task 1's pictures, whole
    expected: str
    obtained: str
    box: tuple[int, int, int, int]
    curve: list[tuple[float, ...]] = field(default_factory=list)
    full_expected: str = ""  # the whole frames, where the report asked for them
    full_obtained: str = ""


@dataclass
class TaskOutcome:
    """One test's result (:class:`vc10.grading.results.TaskResult`'s facts, the pictures saved)."""

    task: int
    name: str
    max_score: float
    tag: str = ""
    passed: bool = False
    summary: str = ""
    change: str = ""
    formulas: list[tuple[str, str, str]] = field(default_factory=list)
    output: list[str] = field(default_factory=list)
    region: str = ""
    method: str = ""
    details: list[str] = field(default_factory=list)
    evidence: list[EvidenceRecord] = field(default_factory=list)
    graders_fault: bool = False
    human_look: str = ""
    javascript: bool = False
    counterexample: Counterexample | None = None
    cause: Cause | None = None


def earns(passed: bool, javascript: bool, webgl: WebGLVerdict) -> bool:
    """The scoring rule, for the child's result and the parent's outcome alike: a shader task's
    pass earns its points only where the page compiles the shader (a page that refuses it draws
    nothing); a JavaScript task's whatever the shader."""
    return passed and (javascript or not webgl.refusals)


@dataclass
class PageShaders:
    """The strings the course page hands ``gl.shaderSource``, for the browser's compiler."""

    vertex: str
    fragment: ShaderSource


@dataclass
class Outcome:
    """One grade as the child and the parent hand it on; ``message`` says why where it is not graded."""

    status: Status
    message: str = ""
    renderer: str | None = None
    gl_version: str | None = None
    source: str = ""  # the shader's label
    javascript: str = ""  # the JavaScript file's label ("" where none was graded)
    tasks: list[TaskOutcome] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    regions: dict[str, str] = field(default_factory=dict)
    compile_errors: list[Diagnostic] = field(default_factory=list)
    webgl: WebGLVerdict = field(default_factory=WebGLVerdict)
    page_shaders: PageShaders | None = None
    thumbnails: dict[str, str] = field(default_factory=dict)  # "student.png", "solution.png": paths
    setup_problems: list[str] = field(default_factory=list)
    memory: dict[str, Any] = field(default_factory=dict)  # the grade's measured peak (the staff's)
    elapsed: float = 0.0
    stderr: str = ""  # the end of a child's stderr that wrote no result.json
    signal: int | None = None  # the signal that stopped it

    @property
    def graded(self) -> bool:
        return self.status is Status.GRADED

    @property
    def exit_code(self) -> int:
        if self.status is Status.STOPPED:
            return Status.STOPPED.exit_code + (self.signal or 15)
        return self.status.exit_code

    def counts(self, task: TaskOutcome) -> bool:
        """Whether ``task``'s pass earns its points (:func:`earns`)."""
        return earns(task.passed, task.javascript, self.webgl)

    def refused(self, task: TaskOutcome) -> bool:
        """Whether the page's refusal of the shader is ``task``'s verdict (a shader task's)."""
        return not task.javascript and bool(self.webgl.refusals)

    def causes(self, test_names: list[str]) -> dict[str, Cause]:
        """Each test's cause that earns nothing, by name, of the kind the class overview groups
        by: a grade that ended otherwise (a time-out, a crash) has its status for every test; a
        shader test the page refuses, the refusal; else the test's own (none where it named none)."""
        if not self.graded:
            return {name: Cause(f"{NOT_GRADED}:{self.status.value}", text=self.message) for name in test_names}
        out = {}
        for t in self.tasks:
            if self.counts(t):
                continue
            if self.refused(t):
                out[t.name] = Cause(PAGE_REFUSED)
            elif t.cause is not None:
                out[t.name] = t.cause
        return out

    def faulty_tasks(self) -> list[str]:
        """The tests not run for the grader's reason."""
        return [t.name for t in self.tasks if t.graders_fault]

    @property
    def graders_fault(self) -> bool:
        return self.status.graders_fault or bool(self.faulty_tasks())

    def to_json(self) -> dict[str, Any]:
        out = asdict(self)
        out["status"] = self.status.value
        return out

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Outcome:
        """The record from :meth:`to_json`'s dict (a key it does not know is an error: the
        child and the parent are one version)."""
        _known(cls, data)
        d = dict(data)
        d["status"] = Status.named(d["status"])
        d["tasks"] = [_task(t) for t in d.get("tasks", [])]
        d["webgl"] = _webgl(d.get("webgl") or {})
        d["compile_errors"] = _diagnostics(d.get("compile_errors", []))
        if d.get("page_shaders") is not None:
            p = d["page_shaders"]
            d["page_shaders"] = PageShaders(p["vertex"], _source(p["fragment"]))
        return cls(**d)

    def write(self, work: Path) -> Path:
        """``result.json`` in the child's scratch folder ``work``."""
        from vc10.core.atomic import write_atomic

        return write_atomic(work / RESULT_FILE, json.dumps(self.to_json()))

    @classmethod
    def read(cls, work: Path) -> Outcome | None:
        """The ``result.json`` the child wrote in ``work`` (None where it wrote none)."""
        path = work / RESULT_FILE
        if not path.is_file():
            return None
        return cls.from_json(json.loads(path.read_text(encoding="utf-8")))


def _known(cls: type, data: dict[str, Any]) -> None:
    unknown = set(data) - {f.name for f in fields(cls)}
    if unknown:
        raise ValueError(f"{cls.__name__}: unknown fields {sorted(unknown)}")


def _diagnostics(items: list[dict[str, Any]]) -> list[Diagnostic]:
    return [Diagnostic(**d) for d in items]


def _webgl(data: dict[str, Any]) -> WebGLVerdict:
    _known(WebGLVerdict, data)
    d = dict(data)
    d["findings"] = _diagnostics(d.get("findings", []))
    if d.get("own_findings") is not None:
        d["own_findings"] = _diagnostics(d["own_findings"])
    return WebGLVerdict(**d)


def _task(data: dict[str, Any]) -> TaskOutcome:
    _known(TaskOutcome, data)
    d = dict(data)
    d["formulas"] = [tuple(f) for f in d.get("formulas", [])]
    d["evidence"] = [_evidence(e) for e in d.get("evidence", [])]
    if d.get("counterexample") is not None:
        d["counterexample"] = _record(Counterexample, d["counterexample"])
    if d.get("cause") is not None:
        d["cause"] = _record(Cause, d["cause"])
    return TaskOutcome(**d)


def _record(cls: type, data: dict[str, Any]) -> Any:
    _known(cls, data)
    return cls(**data)


def _evidence(data: dict[str, Any]) -> EvidenceRecord:
    _known(EvidenceRecord, data)
    d = dict(data)
    d["box"] = tuple(d["box"])
    d["curve"] = [tuple(p) for p in d.get("curve", [])]
    return EvidenceRecord(**d)


def _source(data: dict[str, Any]) -> ShaderSource:
    _known(ShaderSource, data)
    return ShaderSource(
        data["text"],
        data["label"],
        int(data.get("first_line", 1)),
        tuple(data.get("strings", ())),
        tuple(data.get("line_map", ())),
        int(data.get("map_first", 0)),
    )


def write_causes(folder: Path, causes: dict[str, Cause]) -> Path:
    """``causes`` (by test name) in ``folder``'s :data:`CAUSES_FILE`: the facts the class overview
    groups a batch by, kept beside results.json so that a later run's overview has them too."""
    from vc10.core.atomic import write_atomic

    return write_atomic(folder / CAUSES_FILE, json.dumps({name: asdict(c) for name, c in causes.items()}))


def read_causes(folder: Path) -> dict[str, Cause]:
    """What :func:`write_causes` wrote in ``folder``; nothing where it wrote none (a hand-in graded
    by an earlier version) or what is there cannot be read."""
    try:
        data = json.loads((folder / CAUSES_FILE).read_text(encoding="utf-8"))
        return {str(name): _record(Cause, c) for name, c in data.items()}
    except (OSError, ValueError, TypeError, AttributeError):
        return {}
