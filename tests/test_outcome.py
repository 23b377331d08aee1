"""The grading child's outcome: what it writes is what the parent reads back, every field and status."""

from __future__ import annotations

import dataclasses
import json

import pytest

from vc10.core.shaders import ShaderSource
from vc10.errors import Diagnostic
from vc10.grading.outcome import (
    Cause,
    Counterexample,
    EvidenceRecord,
    Outcome,
    PageShaders,
    Status,
    TaskOutcome,
    WebGLVerdict,
    read_causes,
    write_causes,
)


def _sample() -> Outcome:
    """An outcome with every field set to something other than its default."""
    evidence = EvidenceRecord(
        label="t = 0 (back-lit)",
        kind="sphere",
        expected="/w/a-expected.png",
        obtained="/w/a-obtained.png",
        box=(1, 2, 320, 240),
        curve=[(0.0, 0.5, 0.25), (1.0, 0.4, 0.2, 0.3)],
        full_expected="/w/a-full-expected.png",
        full_obtained="/w/a-full-obtained.png",
    )
    task = TaskOutcome(
        task=3,
        name="Task 3: Tangents (JavaScript)",
        max_score=10.0,
        tag="task3-js",
        passed=True,
        summary="Your tangents are right.",
        change="Normalise it.",
        formulas=[("specular", "pow(x, 40)", "pow(x, 20)")],
        output=["line one", "line two"],
        region="found by its markers",
        method="V8",
        details=["worst 0.1"],
        evidence=[evidence],
        graders_fault=True,
        human_look="the render passed, the probe found a difference",
        javascript=True,
        counterexample=Counterexample("triangle 3: a = (1, 0)", "tang = (0, 1)", "tang = (1, 0)"),
        cause=Cause("mistake:swapped", {"swapped": "T and B"}, "Your tangent frame is wrong: T and B swapped."),
    )
    webgl = WebGLVerdict(
        findings=[Diagnostic("f.js", 12, "endless loop: `while (true)`", endless=True), Diagnostic("", None, "mesa")],
        checks=["compileShader"],
        notes=["f.js:3: a warning"],
        judge="Chromium 120 (ANGLE)",
        own_findings=[Diagnostic("f.js", None, "reserved name")],
        alert="Unable to initialize the shader program",
    )
    return Outcome(
        status=Status.GRADED,
        message="why",
        renderer="llvmpipe",
        gl_version="4.5",
        source="shaders/fragmentShader.js",
        javascript="ex11.js",
        tasks=[task],
        notes=["a note"],
        regions={"Task 1: Phong": "found by its markers"},
        compile_errors=[Diagnostic("f.js", 4, "error: x")],
        webgl=webgl,
        page_shaders=PageShaders("void main() {}", ShaderSource("text", "f.js", 7, ("ref", "f.js"), (7, 7, 8), 2)),
        thumbnails={"student.png": "/w/student.png"},
        setup_problems=["gl-matrix 2.8.1: missing"],
        memory={"peak_mb": 300.5, "by_process": {"grading": 200.0}},
        elapsed=1.5,
        stderr="Traceback ...",
        signal=15,
    )


def _unset(obj: object, path: str = "outcome") -> list[str]:
    """The fields of ``obj`` (and of the records it holds) left at their defaults."""
    out = []
    for f in dataclasses.fields(obj):  # type: ignore[arg-type]
        value = getattr(obj, f.name)
        if f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            default = f.default  # MISSING for a field without a default: never equal to a value
        if value == default:
            out.append(f"{path}.{f.name}")
        items = value if isinstance(value, list) else [value]
        for item in items:
            if dataclasses.is_dataclass(item) and not isinstance(item, type):
                out += _unset(item, f"{path}.{f.name}")
    return out


def test_the_sample_sets_every_field():
    # a field added later and left out of the sample would go untested by the round trip
    unset = [u for u in _unset(_sample()) if not u.endswith(".endless")]  # one finding of each kind
    assert unset == [], unset


def test_every_field_survives_the_round_trip_through_json():
    sample = _sample()
    back = Outcome.from_json(json.loads(json.dumps(sample.to_json())))
    assert back == sample
    assert isinstance(back.tasks[0].evidence[0].box, tuple) and isinstance(back.tasks[0].formulas[0], tuple)
    assert back.webgl.refusals == [Diagnostic("", None, "mesa")] and [str(f) for f in back.webgl.loops] == [
        "f.js:12: endless loop: `while (true)`"
    ]


def test_the_file_round_trip(tmp_path):
    sample = _sample()
    sample.write(tmp_path)
    assert Outcome.read(tmp_path) == sample
    assert Outcome.read(tmp_path / "nothing") is None


# The exit codes docs/grading.md gives: 0 graded (whatever the score), 2 bad input, 3 the grader's
# failure, 128 + the signal for a stop; the grader's statuses are never the student's score.
EXPECTED = {
    "graded": (0, False),
    "timeout": (0, False),
    "crash": (0, False),
    "memory": (0, False),
    "input": (2, False),
    "infrastructure": (3, True),
    "error": (3, True),
    "setup": (3, True),
    "stopped": (128 + 2, True),
}


@pytest.mark.parametrize("status", list(Status))
def test_every_status_round_trips_with_its_exit_code_and_fault(status):
    outcome = Outcome(status, "x", signal=2 if status is Status.STOPPED else None)
    back = Outcome.from_json(json.loads(json.dumps(outcome.to_json())))
    assert back == outcome and back.status is status
    assert (back.exit_code, back.graders_fault) == EXPECTED[status.value]


def test_every_status_is_named():
    assert sorted(s.value for s in Status) == sorted(EXPECTED)


def test_a_failed_test_flags_a_graded_outcome_as_the_graders():
    outcome = Outcome(Status.GRADED, tasks=[TaskOutcome(1, "Task 1: Phong", 25.0, graders_fault=True)])
    assert outcome.graders_fault and outcome.exit_code == 0


def test_a_record_of_another_version_is_said_plainly():
    with pytest.raises(ValueError, match="unknown fields"):
        Outcome.from_json({"status": "graded", "score": 3})
    with pytest.raises(ValueError, match="no grading status 'done'"):
        Outcome.from_json({"status": "done"})


def test_a_refused_page_earns_no_shader_task_and_leaves_the_javascript_one():
    shader = TaskOutcome(2, "Task 2: Texture", 25.0, passed=True)
    js = TaskOutcome(3, "Task 3: Tangents (JavaScript)", 10.0, passed=True, javascript=True)
    refused = Outcome(Status.GRADED, tasks=[shader, js], webgl=WebGLVerdict([Diagnostic("f.js", 3, "no")]))
    assert not refused.counts(shader) and refused.counts(js)
    looping = Outcome(Status.GRADED, tasks=[shader], webgl=WebGLVerdict([Diagnostic("f.js", 3, "loop", True)]))
    assert looping.counts(shader)  # an endless loop compiles: it is graded where it hangs


def test_the_causes_a_batch_keeps_round_trip_through_their_file(tmp_path):
    causes = {
        "Task 1: Phong": Cause("behaviour:formula", {"specular": "pow(R.V, 40)"}, "Your specular is pow(R.V, 40)."),
        "Task 2: Texture": Cause("differs"),
    }
    write_causes(tmp_path, causes)
    assert read_causes(tmp_path) == causes
    assert read_causes(tmp_path / "nothing") == {}
    (tmp_path / "causes.json").write_text('{"Task 1: Phong": {"kind": "x", "score": 3}}')
    assert read_causes(tmp_path) == {}  # another version's record: none rather than a wrong one


def test_the_causes_of_an_outcome_are_those_of_the_tests_that_earn_nothing():
    wrong = Cause("mistake:light vector reversed", text="Your Phong is wrong: L reversed.")
    phong = TaskOutcome(1, "Task 1: Phong", 25.0, cause=wrong)
    texture = TaskOutcome(2, "Task 2: Texture", 25.0, passed=True)
    js = TaskOutcome(3, "Task 3: Tangents (JavaScript)", 10.0, cause=Cause("swapped"), javascript=True)
    graded = Outcome(Status.GRADED, tasks=[phong, texture, js])
    assert graded.causes([]) == {"Task 1: Phong": wrong, "Task 3: Tangents (JavaScript)": Cause("swapped")}
    # the page refuses the shader: every shader test's cause is that, a JavaScript test keeps its own
    refused = Outcome(Status.GRADED, tasks=[phong, texture, js], webgl=WebGLVerdict([Diagnostic("f.js", 3, "no")]))
    assert refused.causes([]) == {
        "Task 1: Phong": Cause("page refused"),
        "Task 2: Texture": Cause("page refused"),
        "Task 3: Tangents (JavaScript)": Cause("swapped"),
    }
    timeout = Outcome(Status.TIMEOUT, "the grade took longer than 60 s")
    assert timeout.causes(["Task 1: Phong"]) == {
        "Task 1: Phong": Cause("not graded:timeout", text="the grade took longer than 60 s")
    }


def test_a_stop_is_an_outcome_with_its_signal_and_exit_code():
    from vc10.grading.sandbox.stopping import stopped_outcome

    stop = stopped_outcome(2, 1.5)
    assert (stop.status, stop.signal, stop.exit_code, stop.elapsed) == (Status.STOPPED, 2, 130, 1.5)
    assert "stopped (SIGINT)" in stop.message and stop.graders_fault


def test_a_counterexample_is_said_from_its_fields_and_a_diagnostic_knows_its_lines():
    from vc10.grading import feedback

    found = Counterexample("texCoord = (0.5, 0.5)", "txtColor = (0.3, 0.3, 0.3)", "from uSamplerTexture")
    assert feedback.counterexample(found) == (
        "Counterexample:\ninputs: texCoord = (0.5, 0.5)\nyours: txtColor = (0.3, 0.3, 0.3)\nexpected: from uSamplerTexture"
    )
    error = Diagnostic("student.js", 33, "error: undefined variable")
    assert str(error) == "student.js:33: error: undefined variable"
    assert error.within("student.js", 30, 33) and not error.within("student.js", 34, 40)
    assert not error.within("other.js", 1, 99) and not Diagnostic("student.js", None, "x").within("student.js", 1, 99)


def test_a_grade_that_ends_early_leaves_no_earlier_runs_causes_behind(tmp_path):
    """A batch run again rewrites a hand-in's results.json whatever ends its grade (here the
    rubric cannot be read, so nobody is graded); the causes an earlier run kept beside it must go
    with it, or the overview would file this grade under that run's cause."""
    from vc10.grading.options import GradingOptions
    from vc10.grading.platforms.autograde import grade_submission, prepare

    folder = tmp_path / "alice"
    write_causes(folder, {"Task 1: Phong": Cause("mistake:light vector reversed", text="L reversed.")})
    bad = tmp_path / "rubric.toml"
    bad.write_text("[weights\n")  # not TOML
    grading = prepare(GradingOptions(rubric=bad))
    assert grading.rubric is None, grading.problem
    code = grade_submission(tmp_path / "nothing", folder / "results.json", grading, causes=folder).code
    assert code == 2 and (folder / "results.json").is_file()
    assert not (folder / "causes.json").exists() and read_causes(folder) == {}
