"""The account a sandboxed child runs as (``--user``), shared by the sandbox and the preflight."""

from __future__ import annotations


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
