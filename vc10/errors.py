"""vc10's exceptions.

Every error vc10 raises on purpose derives from :class:`Vc10Error` and names the file and the
problem, so the CLI and the grader can report it without a traceback::

    Vc10Error
    ├── InputError                 bad input from the user: exit code 2
    │   ├── AssetError             a mesh, image or cube map that cannot be used
    │   ├── ShaderError            GLSL that cannot be read or used
    │   │   ├── ShaderCompileError     the driver rejected it (compile or link)
    │   │   └── ShaderInterfaceError   it lacks a name of the exercise's interface
    │   ├── SceneError             a scene description that does not make sense
    │   └── ReferenceMissingError  a reference image that is not there (yet)
    ├── GLFailure                  the GL stack failed: exit code 3
    │   └── ContextError           no EGL context could be created
    ├── MachineError               the machine failed a grade (a helper killed from outside): exit code 3
    └── SetupError                 the grader lacks a part its rubric needs: exit code 3
"""

from __future__ import annotations

import signal
from dataclasses import dataclass
from pathlib import Path


class Vc10Error(Exception):
    """Base of every error vc10 raises deliberately."""

    exit_code = 1


class InputError(Vc10Error):
    """Something the user gave vc10 is wrong; fixing the input fixes it."""

    exit_code = 2


class AssetError(InputError):
    """A mesh, texture or cube map cannot be loaded or used."""

    def __init__(self, path: str | Path, problem: str) -> None:
        self.path = Path(path)
        self.problem = problem
        super().__init__(f"{path}: {problem}")


class ShaderError(InputError):
    """A shader source cannot be read or used."""


@dataclass(frozen=True)
class Diagnostic:
    """One thing a compiler or vc10's rules said of a shader, where (``file``: a label, or what
    the message is of; ``line``: None where it names no line). ``endless``: a loop that never
    ends, which the page compiles and then hangs on (graded where it hangs, never a refusal)."""

    file: str
    line: int | None
    message: str
    endless: bool = False

    def __str__(self) -> str:
        if not self.file:
            return self.message
        return f"{self.file}:{self.line}: {self.message}" if self.line is not None else f"{self.file}: {self.message}"

    @property
    def place(self) -> str:
        """``file:line``, as a sentence names where."""
        return f"{self.file}:{self.line}" if self.line is not None else self.file

    def within(self, file: str, first: int, last: int) -> bool:
        """Whether it names a line of ``file`` from ``first`` to ``last``."""
        return self.file == file and self.line is not None and first <= self.line <= last


class ShaderCompileError(ShaderError):
    """The driver rejected a shader; ``diagnostics`` say where and why, read off its log once
    (:func:`vc10.core.shaders.diagnostics`)."""

    def __init__(self, message: str, diagnostics: list[Diagnostic] | None = None, log: str = "") -> None:
        self.diagnostics = diagnostics or []
        self.log = log
        super().__init__(message)


class ShaderInterfaceError(ShaderError):
    """A shader lacks (or mistypes) a name of the exercise's interface."""


class SceneError(InputError):
    """A scene description is inconsistent or names an unknown option."""


class ReferenceMissingError(InputError):
    """A reference image does not exist; it names where it would be written."""


class GLFailure(Vc10Error):
    """The GL stack failed underneath vc10 (not the user's input)."""

    exit_code = 3


class ContextError(GLFailure):
    """No usable EGL/OpenGL context could be created."""


class MachineError(Vc10Error):
    """The machine ended a grade's helper process from outside (the out-of-memory killer, an
    administrator): the grader's problem, never a student's score; grading again may succeed."""

    exit_code = 3


OUTSIDE_SIGNALS = frozenset({signal.SIGKILL, signal.SIGTERM, signal.SIGINT, signal.SIGHUP, signal.SIGQUIT})
"""Signals no shader or script sends: a child that one ended was ended from outside (a driver's
crash on a shader is SIGSEGV, SIGABRT, SIGBUS, SIGFPE or SIGILL; too much memory is refused by
its limit); vc10's own kills (a timeout, a stop) are told apart before this is asked."""


def killed_from_outside(returncode: int | None) -> str:
    """The words for a child that one of :data:`OUTSIDE_SIGNALS` ended ("killed by SIGKILL from
    outside vc10"; ``returncode`` as subprocess gives it), else ""."""
    if returncode is None or -returncode not in OUTSIDE_SIGNALS:
        return ""
    return f"killed by {signal.Signals(-returncode).name} from outside vc10"


class SetupError(Vc10Error):
    """The grader lacks a part its rubric needs (gl-matrix, Chromium, glslang, a GL context):
    the course staff's problem, never a student's score."""

    exit_code = 3
