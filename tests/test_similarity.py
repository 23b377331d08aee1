"""Who handed in whose code (issue 39): every task region of a class compared with the others and
with reference folders, names, numbers, layout and comments set aside, the template's own text
never counted, the exercise's natural wording weighed down by rarity. No GL: only text is read.

The hand-ins are the corpus's exercise folders (tests/submissions) with task regions written here
by hand: copies disguised as a student disguises them, and formulations written independently."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from vc10.exercise.lighting import LIGHTING
from vc10.grading.handin.exports import discover
from vc10.grading.similarity import classwide
from vc10.grading.similarity.classwide import compare_class

CORPUS = Path(__file__).resolve().parent / "submissions"
SHADER = Path("shaders/fragmentShader.js")
PHONG, TEXTURE, NORMALS, REFLECTION, TANGENTS = (
    "Task 1: Phong",
    "Task 2: Texture",
    "Task 3: Normal mapping",
    "Task 4: Reflection",
    "Task 3: Tangents (JavaScript)",
)

# the course solution's regions as tests/submissions/ok_solution writes them
SOLUTION_PHONG = """\
    vec3 N = normalize(normal);
    vec3 L = normalize(lightPos - position);
    vec3 V = normalize(cameraPos - position);
    vec3 R = reflect(-L, N);
    float diffuse = clamp(dot(N, L), 0.0, 1.0);
    float specular = pow(clamp(dot(R, V), 0.0, 1.0), 50.0);
    return vec2(diffuse, specular);
"""
# the solution's Task 1 disguised: other names, other layout, other comments
DISGUISED_PHONG = """\
    // Phong, as in the lecture
    vec3 nrm=normalize( normal );
    vec3 toLight=normalize( lightPos-position );   /* light */
    vec3 toEye=normalize( cameraPos-position );
    vec3 mirror=reflect( -toLight,nrm );
    float lambert=clamp( dot( nrm,toLight ),0.5,2.0 ); float highlight=pow( clamp( dot( mirror,toEye ),0.0,1.0 ),32.0 );
    return vec2( lambert,highlight );
"""
# written independently: max instead of clamp, other names, another order, one-liners
OWN_PHONG = """\
    vec3 l = normalize(lightPos - position);
    vec3 e = normalize(cameraPos - position);
    vec3 n = normalize(normal);
    vec3 h = 2.0 * dot(n, l) * n - l;
    float spec = max(dot(h, e), 0.0);
    return vec2(max(0.0, dot(n, l)), pow(spec, 50.0));
"""
# the plain textbook form: max instead of clamp, other names, the solution's order
MAX_PHONG = """\
    vec3 n = normalize(normal);
    vec3 toLight = normalize(lightPos - position);
    vec3 toEye = normalize(cameraPos - position);
    float lambert = max(dot(n, toLight), 0.0);
    vec3 mirrored = reflect(-toLight, n);
    float phong = pow(max(dot(mirrored, toEye), 0.0), 50.0);
    return vec2(lambert, phong);
"""
OTHER_PHONG = """\
    const float shininess = 50.0;
    vec2 result = vec2(0.0);
    vec3 lightDir = normalize(lightPos - position);
    result.x = clamp(dot(normalize(normal), lightDir), 0.0, 1.0);
    vec3 viewDir = normalize(cameraPos - position);
    if (result.x > 0.0) {
        result.y = pow(max(dot(viewDir, reflect(-lightDir, normalize(normal))), 0.0), shininess);
    }
    return result;
"""
SOLUTION_NORMALS = """\
    vec3 N = normalize(world_normal.xyz);
    vec3 T = normalize(world_tang.xyz);
    vec3 B = normalize(world_bitang.xyz);
    vec3 nm = normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0);
    vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);
"""
OWN_NORMALS = """\
    mat3 frame = mat3(normalize(world_tang.xyz), normalize(world_bitang.xyz), normalize(world_normal.xyz));
    vec3 texel = texture2D(uSamplerNormalMap, texCoord).rgb * 2.0 - 1.0;
    vec3 normal = normalize(frame * texel);
"""
OTHER_NORMALS = """\
    vec4 t = texture2D(uSamplerNormalMap, texCoord);
    vec3 m = vec3(t.r * 2.0 - 1.0, t.g * 2.0 - 1.0, t.b * 2.0 - 1.0);
    vec3 normal = m.x * world_tang.xyz + m.y * world_bitang.xyz;
    normal = normalize(normal + m.z * world_normal.xyz);
"""
SOLUTION_REFLECTION = """\
    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);
    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);
    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);
    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;
    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;
"""
OWN_REFLECTION = """\
    vec3 eye = normalize(world_pos.xyz - uCameraPos.xyz);
    vec3 bounce = eye - 2.0 * dot(normal, eye) * normal;
    float fresnel = 1.0 - max(dot(-eye, normal), 0.0);
    vec4 colReflected = fresnel * textureCube(uSamplerEnvMap, (uViewSkyboxMatrix * vec4(bounce, 0.0)).xyz);
"""
OTHER_REFLECTION = """\
    vec3 toCam = uCameraPos.xyz - world_pos.xyz;
    toCam = normalize(toCam);
    float w = 1.0 - clamp(dot(toCam, normal), 0.0, 1.0);
    vec3 dir = 2.0 * dot(toCam, normal) * normal - toCam;
    dir = vec3(uViewSkyboxMatrix * vec4(dir, 0.0));
    vec4 colReflected = textureCube(uSamplerEnvMap, dir);
    colReflected *= w;
"""
SOLUTION_TANGENTS = "    tang[0] = M_inv[0] * a[0] + M_inv[1] * b[0];\n"
SCALED_TANGENTS = """\
    vec3.scale(tang, a, M_inv[0]);
    vec3.scaleAndAdd(tang, tang, b, M_inv[1]);
    vec3.normalize(tang, tang);
    vec3.scale(bitang, a, M_inv[2]);
    vec3.scaleAndAdd(bitang, bitang, b, M_inv[3]);
    vec3.normalize(bitang, bitang);
"""
OWN_TANGENTS = """\
    for (var c = 0; c < 3; c++) {
      tang[c] = M_inv[0] * a[c] + M_inv[1] * b[c];
      bitang[c] = M_inv[2] * a[c] + M_inv[3] * b[c];
    }
    vec3.normalize(tang, tang);
    vec3.normalize(bitang, bitang);
"""


def handin(folder: Path, shader: dict[str, str] | None = None, js: str | None = None) -> Path:
    """ok_solution with some of its regions' text replaced (old text -> new text)."""
    shutil.copytree(CORPUS / "ok_solution", folder)
    frag = folder / SHADER
    text = frag.read_text(encoding="utf-8")
    for old, new in (shader or {}).items():
        assert old in text
        text = text.replace(old, new)
    frag.write_text(text, encoding="utf-8")
    if js is not None:
        main = folder / "ex11.js"
        code = main.read_text(encoding="utf-8")
        start = code.index(SOLUTION_TANGENTS)
        end = code.index("    // ================ END TASK 3a)")
        main.write_text(code[:start] + js + code[end:], encoding="utf-8")
    return folder


def compared(root: Path, references: list[Path] = (), threshold: float | None = None) -> classwide.ClassSimilarity:
    entries = discover([root], root.parent / "scratch", LIGHTING.fragment_shader_file)
    return compare_class(entries, list(references), root.parent / "work", LIGHTING, threshold)


def pairs(found: classwide.ClassSimilarity, task: str) -> dict[frozenset[str], float]:
    return {frozenset((p.a.key, p.b.key)): p.share for p in found.pairs if p.task == task}


def own_class(root: Path) -> Path:
    """Three hand-ins, every task (but the one-line Task 2) written its own way: a class in which
    the solution's wording is one hand-in's, not everyone's."""
    handin(root / "sol")
    own = {SOLUTION_PHONG: OWN_PHONG, SOLUTION_NORMALS: OWN_NORMALS, SOLUTION_REFLECTION: OWN_REFLECTION}
    handin(root / "own", own, js=SCALED_TANGENTS)
    other = {SOLUTION_PHONG: OTHER_PHONG, SOLUTION_NORMALS: OTHER_NORMALS, SOLUTION_REFLECTION: OTHER_REFLECTION}
    handin(root / "other", other, js=OWN_TANGENTS)
    return root


def test_a_copy_with_other_names_layout_and_comments_is_found_in_the_class(tmp_path):
    """A class of four: too few regions to weigh by rarity, so said, and every shared statement
    marked, from the region's opening brace (line 22; the signature before it is the template's)
    to the return, less the copy's own comments."""
    root = own_class(tmp_path / "class")
    handin(root / "copy", {SOLUTION_PHONG: DISGUISED_PHONG})
    found = compared(root)
    phong = pairs(found, PHONG)
    assert phong.get(frozenset(("sol", "copy")), 0) >= 0.9, phong
    assert PHONG in found.unweighed
    pair = next(p for p in found.pairs if p.task == PHONG and {p.a.key, p.b.key} == {"sol", "copy"})
    assert not pair.weighed
    sol, copy = (pair.a, pair.b) if pair.a.key == "sol" else (pair.b, pair.a)
    sol_spans, copy_spans = (pair.a_spans, pair.b_spans) if pair.a is sol else (pair.b_spans, pair.a_spans)
    assert pair.lines(sol, sol_spans) == [(22, 29)] and pair.lines(copy, copy_spans) == [(22, 29)]
    marked = "".join(copy.region.text[a:b] for a, b in copy_spans)
    assert "reflect( -toLight,nrm )" in marked and "clamp(" in marked and "lightPos-position" in marked
    assert "Phong, as in the lecture" not in marked and "/* light */" not in marked  # comments are not shared
    assert frozenset(("own", "copy")) not in phong and frozenset(("own", "sol")) not in phong


def variants_class(root: Path) -> Path:
    """The project's correct variants (most the course solution with one line edited): a class of
    18 in which the solution's Phong wording is most of the class's."""
    for folder in sorted(CORPUS.glob("ok_*")):
        shutil.copytree(folder, root / folder.name) if folder.is_dir() else shutil.copy(folder, root / folder.name)
    return root


def test_in_a_class_the_wording_much_of_it_shares_is_left_unmarked(tmp_path):
    root = variants_class(tmp_path / "class")
    handin(root / "own", {SOLUTION_PHONG: OWN_PHONG})
    handin(root / "own-copy", {SOLUTION_PHONG: OWN_PHONG.replace("spec", "s").replace("    vec3", "  vec3")})
    found = compared(root)
    pair = next(p for p in found.pairs if p.task == PHONG and {p.a.key, p.b.key} == {"own", "own-copy"})
    assert pair.weighed and PHONG not in found.unweighed
    marked = "".join(pair.a.region.text[a:b] for a, b in pair.a_spans)
    # `normalize(lightPos - position)`, the class's wording, is not marked; the own reflection is
    assert "2.0 * dot(n, l) * n - l" in marked and "normalize(lightPos - position)" not in marked


def test_wording_more_of_the_class_shares_lowers_a_pairs_share(tmp_path):
    """The same two regions share less where more of the class wrote that wording too (it was
    100 % however many did: the weights cancelled out of the share)."""
    root = variants_class(tmp_path / "class")
    names = ("a", "b", "c", "d", "e", "f")
    for k, name in enumerate(names):
        handin(root / name, {SOLUTION_PHONG: OWN_PHONG.replace("spec", "s" * (k + 1))})
    six = pairs(compared(root), PHONG).get(frozenset(("a", "b")), 0.0)
    for name in names[2:]:
        shutil.rmtree(root / name)
    two = pairs(compared(root), PHONG).get(frozenset(("a", "b")), 0.0)
    assert two >= classwide.DEFAULT_THRESHOLD and six < two - 0.2, (two, six)


def test_a_copy_is_found_against_a_reference_folder(tmp_path):
    root = own_class(tmp_path / "class")
    handin(root / "copy", {SOLUTION_NORMALS: SOLUTION_NORMALS.replace("nm", "tex").replace("T", "Tan")})
    shutil.rmtree(root / "sol")  # the solution is not in the class, only in last year's folder
    refs = tmp_path / "Solutions"
    handin(refs / "W11")
    found = compared(root, [refs])
    listed = [p for p in found.pairs if p.task == NORMALS]
    assert [(p.a.key, p.b.key, p.b.reference) for p in listed] == [("copy", "Solutions/W11", True)]
    assert listed[0].share >= 0.9 and found.references == ["Solutions/W11"]


def test_a_hand_in_identical_to_a_published_solution_is_found_in_every_task(tmp_path):
    """In a class of three, unweighed: every task, Task 2's one statement too."""
    root = own_class(tmp_path / "class")
    shutil.rmtree(root / "sol")
    shutil.copytree(CORPUS / "ok_solution", root / "handed-in")
    refs = tmp_path / "published"
    handin(refs / "W11")
    found = compared(root, [refs])
    with_ref = {p.task: p.share for p in found.pairs if p.a.key == "handed-in" and p.b.reference}
    assert set(with_ref) == {PHONG, TEXTURE, NORMALS, REFLECTION, TANGENTS}, with_ref
    assert all(share == pytest.approx(1.0) for share in with_ref.values())


def doc(key: str, prints: range | list[int], reference: bool = False) -> classwide.Doc:
    """A region with the fingerprints ``prints`` (each its own k-gram), nothing else of it read."""
    from vc10.grading.similarity.fingerprints import Fingerprinted
    from vc10.grading.similarity.handins import RegionText

    found = Fingerprinted({h: [k] for k, h in enumerate(prints)}, [(k, k + 1) for k in range(len(prints) + 5)])
    found.words = ["x"] * (len(prints) + 5)
    return classwide.Doc(key, key, reference, RegionText(REFLECTION, "x" * 200, "glsl", (1,), key), found)


def test_two_references_holding_the_same_solution_do_not_hide_a_copy_of_it():
    """The published solution in this year's and last year's folders: every fingerprint of it is
    every reference's, which weighed it to nothing (listed against one reference, not two). A
    class of twelve regions of their own and one copy of the solution."""
    class_docs = [doc(f"s{k}", range(100 * k + 1000, 100 * k + 1020)) for k in range(12)]
    copy = doc("copy", range(20))
    one = classwide.compare_task(REFLECTION, class_docs + [copy, doc("2023/W11", range(20), True)], 0.4)
    two = classwide.compare_task(
        REFLECTION, class_docs + [copy, doc("2023/W11", range(20), True), doc("2024/W11", range(20), True)], 0.4
    )
    assert [(p.a.key, p.b.key, round(p.share, 3)) for p in one] == [("copy", "2023/W11", 1.0)]
    assert sorted((p.a.key, p.b.key, round(p.share, 3)) for p in two) == [
        ("copy", "2023/W11", 1.0),
        ("copy", "2024/W11", 1.0),
    ]


def test_three_distinct_references_weigh_what_all_of_them_hold_to_nothing():
    class_docs = [doc(f"s{k}", range(100 * k + 1000, 100 * k + 1020)) for k in range(12)]
    refs = [doc(f"r{k}", list(range(10)) + list(range(50 + 20 * k, 60 + 20 * k)), True) for k in range(3)]
    w = classwide.weights(class_docs + refs)
    assert all(w[h] == 0.0 for h in range(10)) and all(w.get(h, 1.0) > 0 for h in range(50, 60))


def test_reference_folders_of_one_name_are_told_apart():
    names = classwide.reference_names([Path("/x/2023/Solutions"), Path("/x/2024/Solutions"), Path("/y/Other")])
    assert names == ["2023/Solutions", "2024/Solutions", "Other"]


def test_two_independent_correct_phong_functions_are_not_listed(tmp_path):
    """clamp and max, other names, other structure: in a class (here the project's correct
    variants), the wording they share is the exercise's; a disguised copy in the same class is
    listed, so the pass does see this region."""
    root = variants_class(tmp_path / "class")
    handin(root / "own", {SOLUTION_PHONG: OWN_PHONG})
    found = compared(root)
    phong = pairs(found, PHONG)
    assert not [k for k in phong if "own" in k], phong
    handin(root / "own-copy", {SOLUTION_PHONG: OWN_PHONG.replace("spec", "s").replace("    vec3", "  vec3")})
    # a copy, less what it shares with the class's wording (`normalize(lightPos - position)`)
    assert pairs(compared(root), PHONG).get(frozenset(("own", "own-copy")), 0) >= classwide.DEFAULT_THRESHOLD
    assert found.threshold == classwide.DEFAULT_THRESHOLD


def test_two_independent_formulations_between_two_are_not_listed_and_said_unweighed(tmp_path):
    """With no class to weigh by, every shared fingerprint counts: the solution's clamp Phong and
    the textbook max form with other names are 60 % alike (listed at any threshold under that
    before); a class this small is listed from SMALL_THRESHOLD on, and said to be unweighed."""
    root = tmp_path / "class"
    handin(root / "sol")
    handin(
        root / "own", {SOLUTION_PHONG: MAX_PHONG, SOLUTION_NORMALS: OWN_NORMALS, SOLUTION_REFLECTION: OWN_REFLECTION}
    )
    found = compared(root, threshold=0.5)
    assert [p for p in found.pairs if p.task in (PHONG, NORMALS, REFLECTION)] == []
    assert {PHONG, NORMALS, REFLECTION} <= set(found.unweighed)
    every = compared(root, threshold=0.0)  # the threshold given does not lower SMALL_THRESHOLD
    assert all(p.share >= classwide.SMALL_THRESHOLD for p in every.pairs)


def test_the_templates_own_code_never_counts(tmp_path):
    """Two students who handed in the template untouched share every line, all of it the
    template's: no pair, and no region of theirs is even compared."""
    root = tmp_path / "class"
    for name in ("first", "second"):
        shutil.copytree(CORPUS / "bad_template", root / name)
    found = compared(root, threshold=0.0)
    assert found.pairs == []
    assert found.compared[PHONG] == 0 and found.compared[REFLECTION] == 0


def test_the_templates_text_inside_a_region_is_left_out(tmp_path):
    """Task 1's region holds the template's signature: a region that is the signature and one
    shared statement shares only that statement."""
    from vc10.grading.similarity.classwide import Reader

    reader = Reader(LIGHTING)
    signature = (
        "  vec2 computeDiffuseSpecIntens(in vec3 position, in vec3 normal, in vec3 cameraPos, in vec3 lightPos)\n"
    )
    bare = reader.tokenizer.fingerprint(signature + "  {\n    return vec2(1, 0);\n  }\n", "glsl", reader.boiler[PHONG])
    assert bare.prints == {}
    body = reader.tokenizer.fingerprint(signature + "  {\n" + SOLUTION_PHONG + "  }\n", "glsl", reader.boiler[PHONG])
    plain = reader.tokenizer.fingerprint(signature + "  {\n" + SOLUTION_PHONG + "  }\n", "glsl")
    assert body.prints and len(body.prints) < len(plain.prints)


def test_renaming_and_layout_change_no_fingerprint_but_another_builtin_does():
    from vc10.grading.similarity.fingerprints import Tokenizer

    tok = Tokenizer()
    a = tok.tokens("float d = clamp(dot(N, L), 0.0, 1.0); // x", "glsl").words
    b = tok.tokens("float   lambert=clamp(dot(nrm,toLight),0.5,2.0);/* y */", "glsl").words
    c = tok.tokens("float d = max(dot(N, L), 0.0);", "glsl").words
    assert a == b == ["float", "V", "=", "clamp", "(", "dot", "(", "V", ",", "V", ")", ",", "N", ",", "N", ")", ";"]
    assert c != a
    js = tok.tokens("vec3.scaleAndAdd(tang, tang, b, M_inv[1]); // c", "javascript").words
    assert js[:3] == ["vec3", ".", "scaleAndAdd"] and js[4] == "V"


def test_winnowing_keeps_the_smallest_hash_of_every_window():
    from vc10.grading.similarity.fingerprints import winnow

    # Schleimer et al.'s example: windows of 4 over these hashes pick 17, 17, 8, 39, 8
    hashes = [77, 74, 42, 17, 98, 50, 17, 98, 8, 88, 67, 39, 77, 74, 42, 17, 98]
    picked = winnow(hashes, 4)
    assert sorted((at, h) for h, ats in picked.items() for at in ats) == [
        (3, 17),
        (6, 17),
        (8, 8),
        (11, 39),
        (15, 17),
    ]


def test_a_region_longer_than_any_written_by_hand_is_compared_with_nobody(tmp_path):
    """Two copies of a 9 kB region (marking them cost the square of their length: 6 s a pair at
    13.5 kB): under the 64 kB cap they were compared, now nobody is."""
    from vc10.grading.similarity.fingerprints import GLSL_BUILTINS
    from vc10.grading.similarity.handins import MAX_REGION_CHARS

    calls = sorted(GLSL_BUILTINS)[:30]
    lines = [f"    x = {calls[k % 30]}({calls[k * 7 % 30]}(a), b);\n" for k in range(MAX_REGION_CHARS // 25)]
    long = "".join(lines) + SOLUTION_REFLECTION
    assert MAX_REGION_CHARS < len(long) < 12 * 1024
    root = own_class(tmp_path / "class")
    for name in ("big", "big-copy"):
        handin(root / name, {SOLUTION_REFLECTION: long})
    found = compared(root)
    assert not [p for p in found.pairs if p.task == REFLECTION and "big" in p.a.key + p.b.key], found.pairs
    assert found.compared[REFLECTION] == 3 and found.compared[PHONG] == 5  # their other regions are


def test_a_failing_similarity_pass_is_said_and_the_class_is_graded(tmp_path, monkeypatch):
    """The pass reads hostile text before anyone is graded: its failure is said on stderr and in
    the overview's section, and grading goes on (it was the batch's traceback)."""
    import io as stdio

    from vc10.grading.classroom.batch import SimilarityOptions, similarities
    from vc10.grading.classroom.overview import write_overview
    from vc10.grading.similarity import output

    def broken(*args, **kwargs):
        raise RecursionError("maximum recursion depth exceeded")

    monkeypatch.setattr(classwide, "compare_class", broken)
    log = stdio.StringIO()
    found = similarities([], SimilarityOptions(), tmp_path / "s", LIGHTING, log)
    assert found is not None and found.pairs == [] and "RecursionError" in found.error
    assert "the similarity pass failed (RecursionError: maximum recursion depth exceeded)" in log.getvalue()
    written = output.write(tmp_path, found, [])
    write_overview(tmp_path, [], list(LIGHTING.test_names), similarity=written)
    page = (tmp_path / "overview.html").read_text(encoding="utf-8")
    assert "The similarity pass failed (RecursionError: maximum recursion depth exceeded)" in page
    assert similarities([], SimilarityOptions(enabled=False), tmp_path / "s", LIGHTING, log) is None


def test_the_pair_sentence_is_neutral_and_says_how_it_was_weighed(tmp_path):
    from vc10.grading.similarity.output import sentence

    root = own_class(tmp_path / "class")
    handin(root / "copy", {SOLUTION_PHONG: DISGUISED_PHONG})
    pair = next(p for p in compared(root).pairs if p.task == PHONG)
    assert sentence(pair) == (
        f"{pair.a.who} and {pair.b.who} are 100 % alike in their Task 1: Phong region "
        "(all their code, not weighted: too few hand-ins)"
    )


def test_every_window_of_the_students_own_k_grams_has_a_fingerprint():
    """The template's k-grams are left out before winnowing, not after: a window whose smallest
    hash was the template's lost its fingerprint, and the student's k-grams in it with it."""
    from vc10.grading.similarity.classwide import Reader
    from vc10.grading.similarity.fingerprints import WINDOW, kgram_hashes

    reader = Reader(LIGHTING)
    signature = (
        "  vec2 computeDiffuseSpecIntens(in vec3 position, in vec3 normal, in vec3 cameraPos, in vec3 lightPos)\n"
    )
    regions = [(PHONG, signature + "  {\n" + body + "  }\n") for body in (SOLUTION_PHONG, OWN_PHONG, OTHER_PHONG)]
    regions += [(NORMALS, body) for body in (SOLUTION_NORMALS, OWN_NORMALS, OTHER_NORMALS)]
    regions += [(REFLECTION, body) for body in (SOLUTION_REFLECTION, OWN_REFLECTION, OTHER_REFLECTION)]
    for task, body in regions:
        # the template's statement amid the student's own (Task 3's `normal = normalize(...)`)
        text = body.replace("\n", "\n    vec3 normal = normalize(world_normal.xyz);\n", 2)
        found = reader.tokenizer.fingerprint(text, "glsl", reader.boiler[task])
        own = [at for at, h in enumerate(kgram_hashes(found.words)) if h not in reader.boiler[task]]
        picked = {at for ats in found.prints.values() for at in ats}
        assert all(picked & set(own[k : k + WINDOW]) for k in range(len(own) - WINDOW + 1)), body


def test_a_pair_page_of_a_small_class_says_it_was_not_weighed(tmp_path):
    from vc10.grading.similarity import output

    root = own_class(tmp_path / "class")
    handin(root / "copy", {SOLUTION_PHONG: DISGUISED_PHONG})
    output.write(tmp_path / "out", compared(root), [])
    page = (tmp_path / "out" / "_similar" / "pair-1.html").read_text(encoding="utf-8")
    assert "too few hand-ins to tell its common wording apart" in page
    assert "Pairs of a class this small are listed from 85 %." in page and "count little" not in page


def test_a_shader_module_longer_than_any_handed_in_is_not_searched_for_regions(tmp_path):
    """A 300 kB shader (the course's is 14 kB; finding the regions of a 1 MB one took 2.2 s):
    none of its regions is compared."""
    from vc10.grading.similarity.handins import MAX_SHADER_CHARS

    root = own_class(tmp_path / "class")
    handin(root / "copy")
    frag = root / "copy" / SHADER
    marker = "  // ======== TASK 1a) ========\n"
    padding = "  // padding\n" * (MAX_SHADER_CHARS // 13 + 10)  # a GLSL comment, before the first region
    frag.write_text(frag.read_text(encoding="utf-8").replace(marker, padding + marker), encoding="utf-8")
    found = compared(root)
    assert not [p for p in found.pairs if "copy" in (p.a.key, p.b.key) and p.task != TANGENTS]
    assert found.compared[PHONG] == 3 and found.compared[TANGENTS] == 4  # its JavaScript region is read


def test_grade_batch_takes_no_similarity_and_a_threshold():
    from vc10.cli import build_parser

    args = build_parser().parse_args(["grade-batch", "x", "--out", "o", "--no-similarity"])
    assert args.no_similarity is True and args.similarity_threshold is None
    args = build_parser().parse_args(["grade-batch", "x", "--out", "o", "--similarity-threshold", "70"])
    assert args.no_similarity is False and args.similarity_threshold == pytest.approx(0.7)
