"""The account a sandboxed child runs as (``--user``), shared by the sandbox and the preflight."""

from __future__ import annotations

from pathlib import Path


def sandbox_user(name: str) -> tuple[int, int]:
    """(uid, gid) of the account the child runs as (``--user``; Gradescope advises running
    student code as a non-root user)."""
    import pwd

    try:
        entry = pwd.getpwnam(name)
    except KeyError:
        from vc10.errors import InputError

        raise InputError(f"--user {name}: no such user on this machine") from None
    return entry.pw_uid, entry.pw_gid


READABLE_COPY_LIMIT = 256 * 1024 * 1024


def readable_copy(src: Path, dest: Path, limit: int = READABLE_COPY_LIMIT) -> Path:
    """A copy of a hand-in under ``dest`` that the sandbox account can read: folders 0755, files
    0644, whatever modes the hand-in arrived with (a zip's members may carry 0600, a folder 0700:
    as the child's account, it could read neither, and a student would get a 0 for the grader's
    set-up). Only folders and regular files are copied, never a link (the hand-in's readers refuse
    those anyway); at most ``limit`` bytes (:class:`InputError` beyond). Returns the copy's path,
    named as the hand-in (the names the student reads stay theirs)."""
    import os
    import shutil

    from vc10.errors import InputError

    dest.mkdir(parents=True, exist_ok=True)
    dest.chmod(0o755)
    target = dest / src.name
    total = 0
    if src.is_file() and not src.is_symlink():
        shutil.copyfile(src, target)
        target.chmod(0o644)
        return target
    for root, _dirs, files in os.walk(src):  # links to folders are not followed
        rel = Path(root).relative_to(src)
        (target / rel).mkdir(parents=True, exist_ok=True)
        (target / rel).chmod(0o755)
        for name in files:
            p = Path(root) / name
            if p.is_symlink() or not p.is_file():
                continue
            total += p.stat().st_size
            if total > limit:
                raise InputError(f"{src.name}: more than {limit // 2**20} MiB to grade")
            shutil.copyfile(p, target / rel / name)
            (target / rel / name).chmod(0o644)
    return target
