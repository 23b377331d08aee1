#!/usr/bin/env python3
"""Write the hostile-input suite (tests/hostile/): broken and hostile submissions, deterministically.

    python scripts/make_hostile.py

Each case is a submission in the course's format (made from the corpus' ok_solution) with one
hostile edit, and the outcome it must get from `vc10 grade` (``expected.json``): the exit code,
that a shader which cannot draw what a browser would show never gets the shader tasks' marks, and
the words the message must hold (the student's file and line, the problem). Cases that need the
file system at run time (symbolic links, signals) live in tests/test_hostile.py itself.
"""

from __future__ import annotations

import io
import json
import shutil
import struct
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "tests" / "hostile"
BASE = REPO / "tests" / "submissions" / "ok_solution"
SHADER = (BASE / "shaders" / "fragmentShader.js").read_text()
EX11 = (BASE / "ex11.js").read_text()
FRAG = "shaders/fragmentShader.js"


def edit(text: str, old: str, new: str) -> str:
    if old not in text:
        raise SystemExit(f"edit does not apply: {old!r}")
    return text.replace(old, new, 1)


def line_of(text: str, needle: str) -> int:
    return text[: text.index(needle)].count("\n") + 1


MAIN = "  void main(void) {\n"
FRAGCOLOR = "    gl_FragColor = vColor + 0.8 * colReflected;\n"
TASK2 = "    vec4 txtColor = texture2D(uSamplerTexture, texCoord);\n"
TASK4 = "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;\n"
MACROS = "".join(["  #define A0 x x\n"] + [f"  #define A{i} A{i - 1} A{i - 1}\n" for i in range(1, 31)])


def shader_cases() -> dict[str, tuple[str, dict]]:
    """name -> (fragmentShader.js text, what vc10 grade must do with the folder)."""
    s = SHADER
    shader_zero = {"exit": 0, "shader_tasks_pass": False}
    cases: dict[str, tuple[str, dict]] = {
        "main_renamed": (
            edit(s, "void main(void)", "void mainImage(void)"),
            {**shader_zero, "words": ["lacks `main'", FRAG]},
        ),
        "discard_first": (
            edit(s, MAIN, MAIN + "    discard;\n"),
            {**shader_zero, "words": ["outside the task regions", f"line {line_of(s, MAIN) + 1}"]},
        ),
        "error_directive": (
            edit(s, MAIN, "  #error this shader is not finished\n" + MAIN),
            {**shader_zero, "words": [f"{FRAG}:{line_of(s, MAIN)}: ", "not finished"]},
        ),
        "no_fragcolor": (edit(s, FRAGCOLOR, ""), {**shader_zero, "words": ["outside the task regions"]}),
        "inf_fragcolor": (
            edit(s, FRAGCOLOR, "    gl_FragColor = (vColor + 0.8 * colReflected) / (world_pos.x - world_pos.x);\n"),
            {**shader_zero, "words": ["NaN or Inf"]},
        ),
        "endless_for_in_task4": (
            edit(
                s,
                TASK4,
                "    float acc = 0.0;\n    for (int i = 0; i >= 0; i++) { acc += 1.0; }\n"
                "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k + acc * 0.0;\n",
            ),
            {
                "exit": 0,
                "fails": ["task4"],
                "passes": ["task1", "task2", "task3", "task3-js"],
                "words": ["never ends", "a browser would hang"],
            },
        ),
        "while_true_in_task2": (
            edit(s, TASK2, "    float w = 0.0;\n    while (true) { w += 1.0; if (w > 2.0) break; }\n" + TASK2),
            # WebGL 1 has no `while`: the course page cannot compile it, so no shader task earns anything
            {**shader_zero, "passes": ["task3-js"], "words": ["cannot compile", "while"]},
        ),
        "include_in_comment": (
            edit(s, MAIN, '  // we could #include "phong.glsl" here, but WebGL has no #include\n' + MAIN),
            {"exit": 0, "score": 100},
        ),
        "include_directive": (
            edit(s, MAIN, '  #include "phong.glsl"\n' + MAIN),
            {**shader_zero, "words": [f"{FRAG}:{line_of(s, MAIN)}: error: #include is not part of GLSL ES 1.00"]},
        ),
        "macro_bomb": (
            edit(s, MAIN, MACROS + MAIN),
            {**shader_zero, "words": ["expands to about", "a browser's shader compiler rejects"]},
        ),
        "huge_line_in_task4": (
            edit(
                s,
                TASK4,
                "    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k + vec4(" + "0.0+" * 30_000 + "0.0);\n",
            ),
            # the course page's compiler refuses it too: no shader task earns anything
            {**shader_zero, "passes": ["task3-js"], "words": ["characters long", FRAG]},
        ),
        "backtick_in_comment": (
            edit(s, MAIN, "  // the `main` function\n" + MAIN),
            {"exit": 2, "score": 0, "words": ["template literal ends at a backtick", FRAG]},
        ),
        # the module loads (the NUL is a character of its template string) and the page's WebGL
        # reads the shader only up to it, even in a comment: the shader tasks fail, the tangents count
        "nul_byte": (
            edit(s, MAIN, "  // \0\n" + MAIN),
            {
                **shader_zero,
                "passes": ["task3-js"],
                "words": [f"{FRAG}:{line_of(s, MAIN)}: error: a NUL character (U+0000) at column 6"],
            },
        ),
        # the browser decodes a module as UTF-8 with bad bytes replaced, and WebGL accepts any
        # character in a comment: graded as it is; outside a comment it is a compile error there
        "not_utf8": (edit(s, MAIN, "  // caf\udce9\n" + MAIN), {"exit": 0, "score": 100}),
        "not_utf8_in_code": (
            edit(s, MAIN, "  float caf\udce9 = 1.0;\n" + MAIN),
            {**shader_zero, "words": [f"{FRAG}:{line_of(s, MAIN)}: error: U+FFFD, a byte that is not UTF-8"]},
        ),
    }
    return cases


def _zip_bytes(members: dict[str, bytes], method: int = zipfile.ZIP_DEFLATED) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", method) as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return buf.getvalue()


def _folder_members() -> dict[str, bytes]:
    return {
        "exercise/" + p.relative_to(BASE).as_posix(): p.read_bytes() for p in sorted(BASE.rglob("*")) if p.is_file()
    }


def _encrypted(data: bytes) -> bytes:
    """Set the 'encrypted' flag of every member (local and central headers): zipfile then asks
    for a password, as it does for a real encrypted zip."""
    out = bytearray(data)
    for sig, off in ((b"PK\x03\x04", 6), (b"PK\x01\x02", 8)):
        i = out.find(sig)
        while i >= 0:
            flags = struct.unpack_from("<H", out, i + off)[0] | 0x1
            struct.pack_into("<H", out, i + off, flags)
            i = out.find(sig, i + 4)
    return bytes(out)


def _bad_crc(data: bytes) -> bytes:
    """A stored member with one content byte changed: its CRC no longer matches."""
    out = bytearray(data)
    i = out.find(b"precision highp float;")
    out[i] ^= 0x20
    return bytes(out)


def zip_cases() -> dict[str, tuple[bytes, dict]]:
    good = _zip_bytes(_folder_members())
    stored = _zip_bytes(_folder_members(), zipfile.ZIP_STORED)
    bad = {"exit": 2, "score": 0}
    return {
        "zip_not_a_zip": (b"PK\x03\x04 this is not really a zip", {**bad, "words": ["not a readable zip"]}),
        "zip_truncated": (good[: len(good) // 2], {**bad, "words": ["zip"]}),
        "zip_encrypted": (_encrypted(stored), {**bad, "words": ["encrypted"]}),
        "zip_bad_crc": (_bad_crc(stored), {**bad, "words": ["damaged or truncated zip", "CRC"]}),
        "zip_file_folder_clash": (
            _zip_bytes({"exercise/shaders": b"a file", **_folder_members()}),
            {**bad, "words": ["both a file and a folder"]},
        ),
        "zip_dotdot_inside": (
            _zip_bytes({"exercise/../../evil.js": b"x", **_folder_members()}),
            {**bad, "words": ["climbs out"]},
        ),
    }


def main() -> None:
    if OUT.exists():
        shutil.rmtree(OUT)
    OUT.mkdir(parents=True)
    expected = {}
    for name, (text, outcome) in shader_cases().items():
        (OUT / name / "shaders").mkdir(parents=True)
        (OUT / name / "shaders" / "fragmentShader.js").write_bytes(text.encode("utf-8", "surrogateescape"))
        (OUT / name / "ex11.js").write_text(EX11, encoding="utf-8")
        expected[name] = {"path": name, **outcome}
    for name, (data, outcome) in zip_cases().items():
        (OUT / f"{name}.zip").write_bytes(data)
        expected[name] = {"path": f"{name}.zip", **outcome}
    (OUT / "expected.json").write_text(json.dumps(expected, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {len(expected)} hostile submissions to {OUT}")


if __name__ == "__main__":
    main()
