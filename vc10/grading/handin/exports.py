"""A class's submissions as the course's platforms export them: who handed in what.

- **Moodle** "Download all submissions": a zip (or its extracted folder) with one folder per
  student named ``Full Name_123456_assignsubmission_file_`` (123456 is the participant number the
  grading worksheet's ``Identifier`` reads as ``Participant 123456``), holding the student's upload:
  a zip of the exercise folder, its loose files, or the folder itself, at any depth.
- **Gradescope** "Export submissions": ``submission_metadata.yml`` (Ruby-symbol keys: each
  ``submission_<id>`` has ``:submitters:`` with ``:name:``, ``:sid:``, ``:email:``) beside one
  ``submission_<id>`` folder each.
- **Plain folders**: each entry a submission, named by its file or folder name.

A folder name in an export is data, never a path to follow: results folders get a sanitised key,
links are skipped, and a zip export is checked (no absolute paths, ``..`` or links) before
anything is extracted. Nothing outside the export is read.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path, PurePath

from vc10.core.console import readable
from vc10.grading.handin.submission import MOODLE_FOLDER, SubmissionError, extract_zip

GRADESCOPE_METADATA = "submission_metadata.yml"
SUBMISSION_SUFFIXES = (".js", ".mjs", ".glsl", ".frag", ".zip")
EXPORT_LIMITS = {"max_members": 200_000, "max_member": 64 * 1024 * 1024, "max_total": 4 * 1024**3}


@dataclass(frozen=True)
class Entry:
    """One student's row: their submission (None when the folder holds none) and who they are."""

    key: str  # the results folder's name: unique, safe
    path: Path | None
    student: str = ""  # the name the platform gives
    identifier: str = ""  # Moodle's participant number, Gradescope's sid (else its submission id)
    source: str = "folder"  # moodle, gradescope, folder
    problem: str = ""  # why there is nothing to grade
    name: str = ""  # the hand-in as written (the key is its file-safe form)

    @property
    def shown(self) -> str:
        """What the course staff call it: the student's name, else the hand-in's own name."""
        return self.student or self.name or self.key


def safe_key(name: str) -> str:
    key = re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._") or "submission"
    return key[:120]


def _unique(entries: list[Entry]) -> list[Entry]:
    seen: dict[str, int] = {}
    out = []
    for e in entries:
        k = e.key
        if k in seen:
            seen[k] += 1
            k = f"{k}-{seen[e.key]}"
        else:
            seen[k] = 1
        out.append(replace(e, key=k))
    return out


def is_moodle(folder: Path) -> bool:
    subs = [p for p in folder.iterdir() if p.is_dir() and not p.is_symlink()]
    return bool(subs) and sum(bool(MOODLE_FOLDER.match(p.name)) for p in subs) >= max(1, len(subs) // 2)


def _upload(folder: Path) -> tuple[Path | None, str]:
    """A Moodle student's upload: their one zip, else the folder with their files (at any depth)."""
    files = [p for p in folder.rglob("*") if p.is_file() and not p.is_symlink()]
    if not files:
        return None, "the student's folder in the export holds no files (nothing was handed in)"
    zips = [p for p in files if p.suffix.lower() == ".zip"]
    others = [p for p in files if p.suffix.lower() != ".zip"]
    if len(zips) == 1 and not any(p.suffix.lower() in SUBMISSION_SUFFIXES for p in others):
        return zips[0], ""
    if not any(p.suffix.lower() in SUBMISSION_SUFFIXES for p in files):
        return None, "the student's folder in the export holds no shader, JavaScript file or zip"
    return folder, ""


def moodle_entries(folder: Path) -> list[Entry]:
    entries = []
    for sub in sorted(p for p in folder.iterdir() if p.is_dir() and not p.is_symlink()):
        m = MOODLE_FOLDER.match(sub.name)
        if not m:
            continue
        path, problem = _upload(sub)
        name, ident = m.group("name").strip(), m.group("id")
        entries.append(
            Entry(safe_key(f"{name}_{ident}"), path, name, ident, "moodle", problem, name=readable(sub.name))
        )
    return entries


def gradescope_entries(folder: Path) -> list[Entry]:
    import yaml

    try:
        meta = yaml.safe_load((folder / GRADESCOPE_METADATA).read_text(encoding="utf-8", errors="replace")) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise SubmissionError(f"{folder / GRADESCOPE_METADATA}: cannot be read as YAML ({exc})") from None
    if not isinstance(meta, dict):
        raise SubmissionError(f"{folder / GRADESCOPE_METADATA}: not a mapping of submissions")
    entries = []
    for sub in sorted(p for p in folder.iterdir() if p.is_dir() and not p.is_symlink()):
        found = meta.get(sub.name)
        info: dict = found if isinstance(found, dict) else {}
        people = info.get(":submitters") or info.get("submitters") or []
        people = [p for p in people if isinstance(p, dict)] if isinstance(people, list) else []
        names = ", ".join(str(p.get(":name") or p.get("name") or "") for p in people).strip(", ")
        sids = ", ".join(str(p.get(":sid") or p.get("sid") or "") for p in people).strip(", ")
        ident = sids or sub.name.removeprefix("submission_")
        files = [p for p in sub.rglob("*") if p.is_file() and not p.is_symlink()]
        problem = "" if files else "the submission folder in the export holds no files"
        entries.append(
            Entry(
                safe_key(sub.name), sub if files else None, names, ident, "gradescope", problem, name=readable(sub.name)
            )
        )
    return entries


def plain_entries(root: Path, shader: PurePath) -> list[Entry]:
    if root.is_dir() and not (root / shader.parts[0]).is_dir() and not (root / shader.name).is_file():
        subs = sorted(
            p
            for p in root.iterdir()
            if not p.name.startswith(".")
            and not p.is_symlink()
            and (p.is_dir() or p.suffix.lower() in SUBMISSION_SUFFIXES)
        )
    else:
        subs = [root]
    return [Entry(p.stem if p.is_file() else p.name, p, name=readable(p.stem if p.is_file() else p.name)) for p in subs]


def looks_like_worksheet(path: Path) -> bool:
    """Moodle's grading worksheet (a CSV whose header names Identifier and Grade), not a hand-in."""
    if not path.is_file() or path.suffix.lower() not in (".csv", ".tsv", ".txt"):
        return False
    try:
        head = path.read_bytes()[:4096]
    except OSError:
        return False
    for enc in ("utf-8-sig", "utf-16", "cp1252"):
        try:
            text = head.decode(enc)
        except UnicodeDecodeError:
            continue
        if "Identifier" in text and "Grade" in text:
            return True
    return False


def discover(roots: list[Path], scratch: Path, shader: PurePath) -> list[Entry]:
    """Every submission under ``roots``: Moodle exports (zip or folder), Gradescope exports, or
    plain folders of submissions; a Moodle zip is checked, then extracted under ``scratch``.
    Moodle's grading worksheet given as a root is refused (it goes to ``--moodle-worksheet``)."""
    entries: list[Entry] = []
    for root in roots:
        if looks_like_worksheet(root):
            raise SubmissionError(
                f"{root}: this is Moodle's grading worksheet, not a submission; pass it with --moodle-worksheet "
                "and the export (Moodle's \"Download all submissions\" zip or folder) as the submission"
            )
    for k, root in enumerate(roots):
        folder = root
        if root.is_file() and root.suffix.lower() == ".zip" and _looks_like_moodle_zip(root):
            folder = extract_zip(root, scratch / f"export-{k}", **EXPORT_LIMITS)
        if folder.is_dir() and (folder / GRADESCOPE_METADATA).is_file():
            entries += gradescope_entries(folder)
        elif folder.is_dir() and is_moodle(folder):
            entries += moodle_entries(folder)
        else:
            entries += plain_entries(root, shader)
    return _names(entries)


def _names(entries: list[Entry]) -> list[Entry]:
    """One results folder per entry; plain ``alice.js`` and ``alice.zip`` keep their suffixes."""
    stems = Counter(e.key for e in entries)
    return _unique(
        [
            replace(
                e,
                key=safe_key(e.path.name),
                name=readable(e.path.name),  # alice.js and alice.zip: each by its whole name
            )
            if stems[e.key] > 1 and e.path is not None and e.source == "folder"
            else replace(e, key=safe_key(e.key))
            for e in entries
        ]
    )


def _looks_like_moodle_zip(path: Path) -> bool:
    import zipfile

    try:
        with zipfile.ZipFile(path) as zf:
            tops = {n.replace("\\", "/").split("/", 1)[0] for n in zf.namelist() if "/" in n.replace("\\", "/")}
    except (zipfile.BadZipFile, OSError):
        return False
    return bool(tops) and sum(bool(MOODLE_FOLDER.match(t)) for t in tops) >= max(1, len(tops) // 2)
