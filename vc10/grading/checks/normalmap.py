"""Task 3's shader test: the renders decide (``vc10.grading.checks.rendered``); its probe finds
the ``normal`` the region defines for chosen frames and normal-map texels.

Each case is one tangent frame (``world_tang``, ``world_bitang``, ``world_normal``) and one texel
of the normal map, which is a float texture holding one texel per case (nearest filtering,
``texCoord`` at that texel's centre); ``uSamplerTexture`` holds a colour no normal map would.
Frames are mesh-like (nearly orthonormal, slightly short, as interpolated vertex vectors are)
or deliberately not orthonormal (lengths 0.5-2, skewed); texels are flat (0.5, 0.5, 1), tilted
in u, tilted in v, or off-axis. Expected, in float64: n' = normalize(2c - 1),
normal = normalize(T^ n'.x + B^ n'.y + N^ n'.z). The whole vector is compared, length included:
the solution's reflection (task 4) uses ``normal`` as it is. The verdict's cases are the mesh-like
ones (what the course's mesh produces); the others tell the causes apart.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import permutations

import moderngl
import numpy as np

from vc10.core.shaders import ShaderSource
from vc10.exercise import formulas
from vc10.exercise.model import Exercise, Task
from vc10.grading.behaviour import normalmap as behaviour
from vc10.grading.checks import rendered
from vc10.grading.handin.regions import RegionMap
from vc10.grading.outcome import Counterexample
from vc10.grading.probes import harness
from vc10.grading.probes.harness import WIDTH, Finding, Inputs, TextureSpec, best_cause, fmt
from vc10.grading.results import TaskResult
from vc10.grading.workbench import Workbench

TOLERANCE = 5e-3  # per component: fp16 texels (lowp samplers) move it by about 1e-3
BASE_TEXEL = np.array([0.2, 0.9, 0.4])
CAPTURE = "vec4(normal, 0.0)"


@dataclass(frozen=True)
class Cases:
    T: np.ndarray  # (N, 3) world_tang.xyz
    B: np.ndarray
    N: np.ndarray
    texel: np.ndarray  # (N, 3) the normal map's texel c
    mesh_like: np.ndarray  # (N,) bool


def cases(n: int = 768, seed: int = 3) -> Cases:
    rng = np.random.default_rng(seed)
    N0 = formulas.unit(rng.normal(size=(n, 3)))
    T0 = formulas.unit(np.cross(N0, rng.normal(size=(n, 3))))
    B0 = np.cross(N0, T0) * rng.choice([-1.0, 1.0], (n, 1))  # mirrored UVs flip B
    mesh_like = np.arange(n) < 2 * n // 3
    shrink = lambda: rng.uniform(0.9, 1.0, (n, 1))  # noqa: E731
    jitter = lambda: rng.normal(scale=0.01, size=(n, 3))  # noqa: E731
    T, B, N = T0 * shrink() + jitter(), B0 * shrink() + jitter(), N0 * shrink() + jitter()
    odd = ~mesh_like
    grow = lambda: rng.uniform(0.5, 2.0, (int(odd.sum()), 1))  # noqa: E731
    T[odd] = formulas.unit(T0[odd] + 0.4 * rng.normal(size=(int(odd.sum()), 3))) * grow()
    B[odd] = formulas.unit(B0[odd] + 0.4 * rng.normal(size=(int(odd.sum()), 3))) * grow()
    N[odd] = N0[odd] * grow()
    kind = np.arange(n) % 4  # flat, tilted in u, tilted in v, off-axis
    a = rng.uniform(0.2, 0.8, n) * rng.choice([-1.0, 1.0], n)
    nprime = np.tile([0.0, 0.0, 1.0], (n, 1))
    nprime[kind == 1, 0] = a[kind == 1]
    nprime[kind == 2, 1] = a[kind == 2]
    off = kind == 3
    nprime[off] = rng.normal(size=(int(off.sum()), 3))
    nprime[off, 2] = np.abs(nprime[off, 2]) + 0.5
    texel = (formulas.unit(nprime) + 1) / 2
    return Cases(T, B, N, texel, mesh_like)


def inputs(c: Cases) -> Inputs:
    n = len(c.T)
    uv, h = harness.texel_uv(n)
    nmap = np.zeros((h * WIDTH, 4))
    nmap[:n, :3], nmap[:, 3] = c.texel, 1.0
    w4 = lambda v: np.concatenate([v, np.zeros((n, 1))], 1)  # noqa: E731
    return Inputs(
        varyings={"world_tang": w4(c.T), "world_bitang": w4(c.B), "world_normal": w4(c.N), "texCoord": uv},
        textures={
            "uSamplerNormalMap": TextureSpec(nmap.reshape(h, WIDTH, 4), linear=False),
            "uSamplerTexture": TextureSpec(np.tile([*BASE_TEXEL, 1.0], (2, 2, 1)), linear=False),
        },
    )


def _frame(c: Cases, nprime: np.ndarray, T: np.ndarray, B: np.ndarray, N: np.ndarray) -> np.ndarray:
    return T * nprime[:, :1] + B * nprime[:, 1:2] + N * nprime[:, 2:]


def predictions(c: Cases) -> dict[str, list[np.ndarray]]:
    """The right normal ("") and each known mistake's, by the exercise's names (a mistake may
    have several spellings: the best-matching one counts)."""
    unit = formulas.unit_or_zero
    Th, Bh, Nh = unit(c.T), unit(c.B), unit(c.N)
    np_ = unit(2 * c.texel - 1)
    flip = lambda k: np_ * np.where(np.arange(3) == k, -1.0, 1.0)  # noqa: E731
    vectors = {"T": Th, "B": Bh, "N": Nh}
    wrong_frames = [
        unit(_frame(c, np_, vectors[x], vectors[y], vectors[z]))
        for x, y, z in permutations("TBN")
        if (x, y, z) not in (("T", "B", "N"), ("B", "T", "N"))
    ]
    return {
        "": [unit(_frame(c, np_, Th, Bh, Nh))],
        "normal map ignored": [Nh],
        "texel not mapped to [-1, 1]": [unit(_frame(c, c.texel, Th, Bh, Nh))],
        "T and B swapped": [unit(_frame(c, np_, Bh, Th, Nh))],
        "green channel flipped": [unit(_frame(c, flip(1), Th, Bh, Nh))],
        "red channel flipped": [unit(_frame(c, flip(0), Th, Bh, Nh))],
        "normal not normalised": [_frame(c, np_, Th, Bh, Nh)],
        "frame not normalised": [unit(_frame(c, np_, c.T, c.B, c.N))],
        "frame built from the wrong vectors": wrong_frames,
        "normal map sampled from uSamplerTexture": [
            unit(_frame(c, np.tile(unit(2 * BASE_TEXEL - 1), (len(c.T), 1)), Th, Bh, Nh))
        ],
    }


def _error(out: np.ndarray, preds: list[np.ndarray]) -> np.ndarray:
    errs = [np.nan_to_num(np.abs(out[:, :3].astype(np.float64) - p), nan=np.inf).max(axis=1) for p in preds]
    return np.min(errs, axis=0) / TOLERANCE


def moved(c: Cases, seed: int = 33) -> list[Cases]:
    """``c`` with world_tang, world_bitang, world_normal and the texel moved one at a time (as
    :data:`vc10.grading.behaviour.normalmap.INPUTS`), to tell which inputs a normal depends on."""
    rng = np.random.default_rng(seed)
    n = len(c.T)
    turn = lambda v: formulas.unit(v + rng.normal(scale=0.6, size=(n, 3))) * np.linalg.norm(v, axis=1, keepdims=True)  # noqa: E731
    texel = (formulas.unit(2 * c.texel - 1 + rng.normal(scale=0.4, size=(n, 3))) + 1) / 2
    return [replace(c, T=turn(c.T)), replace(c, B=turn(c.B)), replace(c, N=turn(c.N)), replace(c, texel=texel)]


def judge(out: np.ndarray, c: Cases, known: set[str], moved_out: list[np.ndarray] | None = None) -> Finding:
    """``known``: the catalogue's mistakes' names (the only ones named); ``moved_out``: the
    region's normals on :func:`moved`'s cases."""
    preds = predictions(c)
    errors = {k: _error(out, p) for k, p in preds.items()}
    right = errors.pop("")
    ok = right <= 1.0
    decide = c.mesh_like
    share = float(ok[decide].mean())
    nonfinite = int((~np.isfinite(out[:, :3])).any(axis=1).sum())
    passed = bool(ok[decide].all()) and nonfinite == 0
    if ok.all():
        return Finding(True, 1.0)
    pool = np.flatnonzero(~ok & decide) if (~ok & decide).any() else np.flatnonzero(~ok)
    i = int(pool[np.argmax(np.nan_to_num(right[pool], nan=np.inf))])
    got, exp = out[i, :3].astype(np.float64), preds[""][0][i]
    length = float(np.linalg.norm(got)) if np.isfinite(got).all() else float("nan")
    example = Counterexample(
        f"world_tang = {fmt(c.T[i])}, world_bitang = {fmt(c.B[i])}, world_normal = {fmt(c.N[i])}, "
        f"normal-map texel c = {fmt(c.texel[i])}",
        f"normal = {fmt(got)}{f' (length {length:.3g})' if abs(length - 1) > 1e-2 else ''}",
        f"normal = {fmt(exp)}",
    )
    cause = best_cause(errors, np.ones(len(right), bool), float(ok.mean()), known)
    said = None if cause else behaviour.describe(out, c.T, c.B, c.N, c.texel, BASE_TEXEL, TOLERANCE, moved_out)
    note = "" if passed else f"agrees on {100 * share:.1f} % of the {int(decide.sum())} mesh-like cases"
    return Finding(passed, share, cause, counterexample=example, nonfinite=nonfinite, details=note, behaviour=said)


def probe(ctx: moderngl.Context, source: ShaderSource, exercise: Exercise) -> Finding:
    """Run ``source`` (the student's region with its capture line) on the cases and judge it."""
    c = cases()
    runs = harness.run(ctx, source, [inputs(x) for x in (c, *moved(c))], exercise)
    return judge(runs[0], c, harness.known_names(exercise), runs[1:])


def grade(bench: Workbench, regions: RegionMap, task: Task) -> TaskResult:
    """The test's entry point: the renders decide, :func:`probe` explains them."""
    return rendered.grade(bench, regions, task, rendered.Probe(CAPTURE, probe))
