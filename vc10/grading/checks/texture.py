"""Task 2's test: the renders decide (``vc10.grading.checks.rendered``); its probe says which
texture the region samples for ``txtColor``, and at which coordinates.

Both 2D samplers are bound to coded float textures whose texels hold their own coordinates,
(s, t, 0.25) in ``uSamplerTexture`` and (s, t, 0.75) in ``uSamplerNormalMap`` (linear filtering
of a linear ramp returns the lookup coordinates exactly), and the vertex colour is a colour
neither texture holds; so the student's ``txtColor`` says which sampler was read and where.
Expected: ``uSamplerTexture`` at ``texCoord``.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from vc10.core.shaders import ShaderSource
from vc10.exercise.model import Exercise, Task
from vc10.grading.behaviour import texture as behaviour
from vc10.grading.checks import rendered
from vc10.grading.handin.regions import RegionMap
from vc10.grading.outcome import Counterexample
from vc10.grading.probes import harness
from vc10.grading.probes.harness import Finding, Inputs, TextureSpec, best_cause, fmt
from vc10.grading.results import TaskResult
from vc10.grading.workbench import Workbench

SIZE = 128
BASE_ID, NORMAL_ID = 0.25, 0.75
IDS = {"uSamplerTexture": BASE_ID, "uSamplerNormalMap": NORMAL_ID}
VERTEX_COLOUR = np.array([0.9, 0.15, 0.6, 1.0])
TOLERANCE = 4e-3  # per channel: lowp samplers return fp16 (2.4e-4 here); a flip moves by > 0.06
CAPTURE = "vec4(txtColor)"


def _coded(ident: float, moved: bool = False) -> TextureSpec:
    """(s, t, ident): each texel its own coordinates; ``moved``: every channel another value, (1 -
    s, 1 - t, ident + 0.1), to tell whether a region reads this texture at all."""
    s = (np.arange(SIZE) + 0.5) / SIZE
    tt, ss = np.meshgrid(s, s, indexing="ij")  # row j is t = (j + 0.5) / SIZE: row 0 first, as uploaded
    if moved:
        ss, tt, ident = 1 - ss, 1 - tt, ident + 0.1
    return TextureSpec(np.stack([ss, tt, np.full_like(ss, ident), np.ones_like(ss)], -1))


@dataclass(frozen=True)
class Cases:
    uv: np.ndarray  # (N, 2) texCoord
    colour: np.ndarray  # (N, 4) the vertex colour: red and green vary, blue is no texture's


def cases(n: int = 512, seed: int = 2) -> Cases:
    rng = np.random.default_rng(seed)
    colour = np.tile(VERTEX_COLOUR, (n, 1))
    colour[:, :2] = rng.uniform(0.1, 0.95, (n, 2))  # so `* color` and `+ color` can be told apart
    return Cases(uv=rng.uniform(0.06, 0.94, (n, 2)), colour=colour)


def inputs(c: Cases, moved: str = "") -> Inputs:
    """The probe's inputs; ``moved``: the sampler whose texture is :func:`_coded`'s moved one."""
    return Inputs(
        varyings={"texCoord": c.uv, "color": c.colour},
        textures={name: _coded(ident, name == moved) for name, ident in IDS.items()},
    )


def predictions(c: Cases) -> dict[str, np.ndarray]:
    """(N, 3) rgb: the right answer ("") and each known mistake's, by the exercise's names."""
    u, v = c.uv[:, 0], c.uv[:, 1]
    base, nmap = np.full_like(u, BASE_ID), np.full_like(u, NORMAL_ID)
    return {
        "": np.stack([u, v, base], -1),
        "texture flipped in v": np.stack([u, 1 - v, base], -1),
        "texture flipped in u": np.stack([1 - u, v, base], -1),
        "u and v swapped": np.stack([v, u, base], -1),
        "normal map sampled for the colour": np.stack([u, v, nmap], -1),
        "vertex colour kept": c.colour[:, :3],
    }


def _error(out: np.ndarray, pred: np.ndarray) -> np.ndarray:
    d = np.abs(out[:, :3].astype(np.float64) - pred)
    return np.nan_to_num(d, nan=np.inf).max(axis=1) / TOLERANCE


def describe(rgb: np.ndarray, colour: np.ndarray) -> str:
    """A txtColor read off the coded textures, in the student's terms."""
    if not np.isfinite(rgb).all():
        return f"txtColor = {fmt(rgb)} (not a number)"
    if np.abs(rgb - colour[:3]).max() < TOLERANCE:
        return "txtColor is the vertex colour `color`"
    for ident, name in ((BASE_ID, "uSamplerTexture"), (NORMAL_ID, "uSamplerNormalMap")):
        if abs(rgb[2] - ident) < TOLERANCE:
            return f"txtColor comes from {name} at ({rgb[0]:.3f}, {rgb[1]:.3f})"
    return f"txtColor = {fmt(rgb)}, which is no texel of either texture at any coordinates"


def judge(out: np.ndarray, c: Cases, known: set[str], moved: list[np.ndarray] | None = None) -> Finding:
    """``known``: the names of the catalogue's mistakes (the only ones named); ``moved``: the
    outputs with each sampler's texture moved (as :data:`IDS`), which say which textures are read."""
    preds = predictions(c)
    errors = {k: _error(out, p) for k, p in preds.items()}
    right = errors.pop("")
    ok = right <= 1.0
    share = float(ok.mean())
    nonfinite = int((~np.isfinite(out[:, :3])).any(axis=1).sum())
    if ok.all():
        return Finding(True, share)
    i = int(np.argmax(np.nan_to_num(right, nan=np.inf)))
    example = Counterexample(
        f"texCoord = ({c.uv[i, 0]:.3f}, {c.uv[i, 1]:.3f}), color = {fmt(c.colour[i, :3])}",
        describe(out[i, :3].astype(np.float64), c.colour[i]),
        f"txtColor from uSamplerTexture at ({c.uv[i, 0]:.3f}, {c.uv[i, 1]:.3f})",
    )
    cause = best_cause(errors, np.ones(len(right), bool), share, known)
    read = None if moved is None else {name for name, m in zip(IDS, moved) if not _same(m, out)}
    said = None if cause else behaviour.describe(out, c.uv, c.colour[:, :3], IDS, TOLERANCE, read)
    return Finding(False, share, cause, counterexample=example, nonfinite=nonfinite, behaviour=said)


def probe(ctx: moderngl.Context, source: ShaderSource, exercise: Exercise) -> Finding:
    """Run ``source`` (the student's region with its capture line) on the cases and judge it."""
    c = cases()
    runs = harness.run(ctx, source, [inputs(c), *(inputs(c, name) for name in IDS)], exercise)
    return judge(runs[0], c, harness.known_names(exercise), runs[1:])


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Two runs' outputs equal on every case (NaN where NaN), beyond float tolerance nowhere."""
    x, y = a[:, :4].astype(np.float64), b[:, :4].astype(np.float64)
    return bool(np.all((np.abs(x - y) <= 1e-5) | (np.isnan(x) & np.isnan(y))))


def grade(bench: Workbench, regions: RegionMap, task: Task) -> TaskResult:
    """The test's entry point: the renders decide, :func:`probe` explains them."""
    return rendered.grade(bench, regions, task, rendered.Probe(CAPTURE, probe))
