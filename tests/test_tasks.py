"""Task regions in the course's own format: markers, fallbacks, splicing, code outside the regions.

Fixtures are written from EXERCISE.md's "What students hand in": the course's marker lines
(``// ======== TASK 2b) ========``, task 1a closing with 6 ``=``), 2 spaces outside ``main``, 4 in.
"""

from __future__ import annotations

import re

import pytest

from vc10.core.resources import shader_path
from vc10.core.shaders import REFERENCE_LINE_BASE, ShaderSource, compile_program, load_shader
from vc10.errors import ShaderCompileError
from vc10.exercise.lighting import LIGHTING
from vc10.grading.handin.regions import find_regions, markers
from vc10.grading.handin.splicing import (
    REF_PREFIX,
    collision_proof,
    outside_only,
    splice_into_reference,
    splice_own_file,
)
from vc10.grading.handin.tokens import format_ranges, outside_differences

SOLUTION = load_shader(shader_path("solution.frag"))
TEMPLATE = load_shader(shader_path("template.frag"))
DEFINES = {1: "vec2 computeDiffuseSpecIntens(", 2: "vec4 txtColor", 3: "vec3 normal", 4: "vec4 colReflected"}

NUMBERS = tuple(t.number for t in LIGHTING.tasks)


def test_shipped_shaders_use_the_course_markers_exactly():
    for src in (SOLUTION, TEMPLATE):
        lines = src.text.splitlines()
        assert "  // ======== TASK 1a) ========" in lines and "  // ====== END TASK 1a) ======" in lines
        for label in ("2b", "3a", "4a"):
            assert f"    // ======== TASK {label}) ========" in lines
            assert f"    // ======== END TASK {label}) ========" in lines
        regions = find_regions(src)
        assert sorted(regions.regions) == [1, 2, 3, 4] and all(r.by_markers for r in regions.regions.values())
        for n, r in regions.regions.items():
            assert DEFINES[n] in r.body(src)


def test_solution_and_template_share_the_code_outside_the_regions():
    assert outside_differences(find_regions(SOLUTION), find_regions(TEMPLATE)) == []


@pytest.mark.parametrize(
    "begin, end",
    [
        ("    // ======== TASK 2b) ========", "    // ======== END TASK 2b) ========"),
        ("// ==== TASK 2b) ====", "// ==== END TASK 2b) ===="),  # other runs of '=', no indentation
        ("    // TASK 2b) ========", "    // END TASK 2b)"),  # missing '='
        ("    // ======== TASK 2b ========", "    // ======== END TASK 2b ========"),  # no ')'
        ("    // ======== task 2b) ========", "    // ======== end task 2b) ========"),  # case
        ("    // ======== TASK 2b) texture lookup, done! ========", "    // ======== END TASK 2b) (finally) ===="),
        ("    // TASK 2: Texture", "    // END TASK 2"),  # vc10's older spelling
        ("    /* ======== TASK 2b) ======== */", "    /* ======== END TASK 2b) ======== */"),
    ],
)
def test_marker_spellings_are_recognised(begin, end):
    text = SOLUTION.text.replace("    // ======== TASK 2b) ========", begin).replace(
        "    // ======== END TASK 2b) ========", end
    )
    regions = find_regions(ShaderSource(text, "f.js"))
    r = regions.regions[2]
    assert r.by_markers and r.body(regions.source).strip() == "vec4 txtColor = texture2D(uSamplerTexture, texCoord);"


def test_comments_that_mention_a_task_are_not_markers():
    text = SOLUTION.text.replace("    // Phong model", "    // Phong model: see TASK 1a) above, and // TODO TASK 4")
    assert [m.task for m in markers(text)] == [1, 1, 2, 2, 3, 3, 4, 4]


def _without_markers(text: str, labels: str = "1a 2b 3a 4a") -> str:
    for label in labels.split():
        text = re.sub(rf"[ \t]*// =+ (END )?TASK {label}\) =+\n", "", text)
    return text


def test_regions_without_markers_are_found_by_what_they_define():
    src = ShaderSource(_without_markers(SOLUTION.text), "f.js")
    regions = find_regions(src)
    bodies = {n: regions.regions[n].body(src) for n in NUMBERS}
    assert "computeDiffuseSpecIntens" in bodies[1] and bodies[1].rstrip().endswith("}")
    assert "txtColor" in bodies[2] and "normal" not in bodies[2]
    assert "vec3 nm" in bodies[3] and "vec3 normal" in bodies[3] and "txtColor" not in bodies[3]
    assert "diffuseIntensitySpec" not in bodies[3]
    assert "vec3 r = reflect" in bodies[4] and "gl_FragColor" not in bodies[4] and "vColor" not in bodies[4]
    for n in NUMBERS:
        assert "no TASK" in regions.describe(n) and "found by" in regions.describe(n)


def test_one_damaged_region_leaves_the_others_by_their_markers():
    text = SOLUTION.text.replace("    // ======== END TASK 3a) ========\n", "")
    regions = find_regions(ShaderSource(text, "f.js"))
    assert [regions.regions[n].by_markers for n in NUMBERS] == [True, True, False, True]
    assert "no END TASK 3a) marker" in regions.describe(3)
    assert regions.regions[3].body(regions.source).count("vec3 normal") == 1


def test_swapped_markers_below_an_intact_region_find_the_task_where_it_is():
    """Task 3's END line above its TASK line, task 2's markers intact above both: task 3's
    region is its own code (after task 2's region), not the part of the slot before task 2's."""
    begin, end = "    // ======== TASK 3a) ========", "    // ======== END TASK 3a) ========"
    text = SOLUTION.text.replace(begin, "\0").replace(end, begin).replace("\0", end)
    regions = find_regions(ShaderSource(text, "f.js"))
    assert regions.regions[2].by_markers and not regions.regions[3].by_markers
    body = regions.regions[3].body(regions.source)
    assert body.count("vec3 normal") == 1 and "txtColor" not in body
    assert "the END marker comes before the TASK marker" in regions.describe(3)


def test_a_repeated_marker_is_named():
    text = SOLUTION.text.replace(
        "    // ======== TASK 4a) ========", "    // ======== TASK 4a) ========\n    // ======== TASK 4a) ========"
    )
    regions = find_regions(ShaderSource(text, "f.js"))
    assert "marker repeated" in regions.describe(4) and "colReflected" in regions.regions[4].body(regions.source)


def test_a_region_that_is_nowhere_says_why():
    text = _without_markers(SOLUTION.text, "4a").replace("vec4 colReflected = ", "vec4 reflected = ")
    regions = find_regions(ShaderSource(text, "f.js"))
    assert 4 not in regions.regions and "colReflected" in regions.describe(4)


def test_collision_proof_keeps_the_border_name_only():
    body = find_regions(SOLUTION).regions[4].body(SOLUTION)
    out = collision_proof(body, "colReflected")
    assert "vec4 colReflected" in out and f"vec3 {REF_PREFIX}V" in out and f"float {REF_PREFIX}k" in out
    assert re.search(r"(?<!_)\bV\b", out) is None and "normal" in out  # `normal` is read, not declared


def test_splice_keeps_the_students_file_and_replaces_only_the_other_regions():
    student = SOLUTION.text.replace("  void main(void) {", "  float helper(float x) { return x; }\n  void main(void) {")
    student = student.replace("texture2D(uSamplerTexture, texCoord)", "texture2D(uSamplerTexture, texCoord.yx)")
    stu = find_regions(ShaderSource(student, "student.js", first_line=2))
    tpl = find_regions(TEMPLATE)
    spliced = splice_own_file(stu, tpl, 2)
    assert "float helper" in spliced.text and "texCoord.yx" in spliced.text
    assert "vec4 colReflected = vec4(0.0, 0.0, 0.0, 0.0);" in spliced.text  # the template's region 4
    assert "reflect(" not in spliced.text.split("void main")[1]  # the student's region 4 is gone
    assert spliced.strings == (TEMPLATE.label, "student.js")
    only = outside_only(stu, tpl)
    assert "texCoord.yx" not in only.text and "float helper" in only.text


def test_spliced_diagnostics_name_the_right_file_and_line(ctx):
    vert = load_shader(shader_path("bauble.vert"))
    text = SOLUTION.text.replace(
        "vec4 txtColor = texture2D(uSamplerTexture, texCoord);",
        "vec4 txtColor = texture2D(uSamplerTexture, texCoord) + oops;",
    )
    student = ShaderSource(text, "student.js", first_line=2)
    line = 2 + text.splitlines().index("    vec4 txtColor = texture2D(uSamplerTexture, texCoord) + oops;")
    ref = find_regions(SOLUTION)
    stu = find_regions(student)
    for spliced in (splice_own_file(stu, ref, 2), splice_into_reference(stu, ref, 2)):
        with pytest.raises(ShaderCompileError) as err:
            compile_program(ctx, vert, spliced)
        assert any(
            d.within("student.js", line, line) and d.message.startswith("error") for d in err.value.diagnostics
        ), err.value.diagnostics
    # an error in a reference region is the reference's, at the reference's own line
    assert spliced.locate(0, REFERENCE_LINE_BASE + 7) == (SOLUTION.label, 7)
    assert spliced.locate(0, 41) == ("student.js", 41)


def test_outside_differences_ignore_comments_and_spacing():
    reformatted = SOLUTION.text.replace("float ambient=0.3;", "float   ambient = 0.3 ; // mine").replace(
        "    // Phong model\n", "\n\n    /* the Phong model */\n"
    )
    assert outside_differences(find_regions(ShaderSource(reformatted, "f.js")), find_regions(TEMPLATE)) == []
    changed = SOLUTION.text.replace("float specular=0.5;", "float specular=0.7;")
    ranges = outside_differences(find_regions(ShaderSource(changed, "f.js")), find_regions(TEMPLATE))
    line = changed.splitlines().index("    float specular=0.7;") + 1
    assert format_ranges(ranges) == str(line)
