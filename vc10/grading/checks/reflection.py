"""Task 4's test: the renders decide (``vc10.grading.checks.rendered``); its probe finds the
direction the region looks up in ``uSamplerEnvMap`` and the weight it
gives the reflection.

``uSamplerEnvMap`` is a float cube map whose every texel holds its own direction (unit, alpha
1), so ``textureCube(uSamplerEnvMap, r) * k`` comes back as k times the direction of r: the
student's ``colReflected`` says both the lookup direction (its direction) and the weight (its
length). Region 3 is the course solution's on a flat normal-map texel, so ``normal`` is the
normalised ``world_normal``; ``uCameraPos`` is (0, 0, 0, 0), as the course page leaves it; each
case is drawn under three skybox matrices: the course's at t = 3 and t = 6.3 and a rotation about
a tilted axis. Expected, in float64: I = normalize(position - camera), r = reflect(I, N) rotated
as a direction by ``uViewSkyboxMatrix``, k = 1 - clamp(V.N, 0, 1) with V = -I.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cache

import moderngl
import numpy as np

from vc10.core import transforms as tf
from vc10.core.shaders import ShaderSource
from vc10.exercise import formulas
from vc10.exercise.model import Exercise, Task
from vc10.grading.behaviour import reflection as behaviour
from vc10.grading.checks import rendered
from vc10.grading.handin.regions import RegionMap
from vc10.grading.outcome import Counterexample
from vc10.grading.probes import harness
from vc10.grading.probes.harness import WIDTH, Finding, Inputs, TextureSpec, best_cause, fmt
from vc10.grading.results import TaskResult
from vc10.grading.workbench import Workbench

CUBE = 128
ANGLE = 0.02  # rad: a texel is 0.016 rad; the mistakes move the direction by far more
WEIGHT = 0.01
CAPTURE = "vec4(colReflected)"


def skybox_matrices() -> dict[str, np.ndarray]:
    """uViewSkyboxMatrix (row-major float32) for each run of the probe."""
    out = {}
    for t in (3.0, 6.3):
        out[f"the skybox at t = {t:g}"] = tf.rotate_y(tf.translate(tf.identity(), (0.0, -25.0, -60.0)), -t / 2)
    axis = formulas.unit(np.array([0.3, 1.0, 0.5]))
    c, s = np.cos(0.9), np.sin(0.9)
    x, y, z = axis
    rot = np.array(
        [
            [c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
            [y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s],
            [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)],
        ]
    )
    m = np.eye(4)
    m[:3, :3] = rot
    out["a skybox turned 0.9 rad about (0.3, 1, 0.5)"] = m.astype(np.float32)
    return out


@cache
def direction_cube(n: int = CUBE) -> np.ndarray:
    """(6, n, n, 4): each texel's own unit direction (OpenGL's cube-map face table), alpha 1."""
    s = 2 * (np.arange(n) + 0.5) / n - 1
    tc, sc = np.meshgrid(s, s, indexing="ij")  # row j is t, column i is s
    one = np.ones_like(sc)
    faces = [
        (one, -tc, -sc),  # +X
        (-one, -tc, sc),  # -X
        (sc, one, tc),  # +Y
        (sc, -one, -tc),  # -Y
        (sc, -tc, one),  # +Z
        (-sc, -tc, -one),  # -Z
    ]
    dirs = np.stack([formulas.unit(np.stack(f, -1)) for f in faces])
    return np.concatenate([dirs, np.ones((6, n, n, 1))], -1)


@dataclass(frozen=True)
class Cases:
    position: np.ndarray  # (N, 3) world_pos.xyz (eye space)
    world_normal: np.ndarray  # (N, 3) unit world_normal.xyz
    camera: np.ndarray  # (3,) uCameraPos.xyz
    texel: np.ndarray  # (N, 3) the normal map's texel: flat on half the cases, tilted on the others
    light: np.ndarray  # (N, 3) world_light.xyz: a region that reflects the light's vector is seen

    @property
    def tangent(self) -> np.ndarray:
        return formulas.unit(np.cross(self.world_normal, [0.3, 0.5, 0.8]))

    @property
    def normal(self) -> np.ndarray:
        """Region 3's ``normal`` (the solution's): the texel turned into the T, B, N frame."""
        N, T = self.world_normal, self.tangent
        nprime = formulas.unit(2 * self.texel - 1)
        return formulas.unit(T * nprime[:, :1] + np.cross(N, T) * nprime[:, 1:2] + N * nprime[:, 2:])


def cases(n: int = 384, seed: int = 4) -> Cases:
    rng = np.random.default_rng(seed)
    p = rng.uniform([-15, -15, -75], [15, 15, -45], (n, 3))
    V = formulas.unit(-p)
    nrm = formulas.unit(rng.normal(size=(n, 3)))
    facing = np.arange(n) % 8 != 0  # most face the camera, as visible surfaces do
    flip = facing & (formulas.dot(nrm, V) < 0)
    nrm[flip] *= -1
    # tilted texels on every other case, so a reflection about world_normal differs from one about `normal`
    tilt = np.tile([0.0, 0.0, 1.0], (n, 1))
    odd = np.arange(n) % 2 == 1
    tilt[odd, :2] = rng.uniform(-0.5, 0.5, (int(odd.sum()), 2))
    texel = _texels(tilt)
    light = rng.uniform([-40, 10, -60], [40, 60, 20], (n, 3))  # drawn last: the cases before stay as they were
    c = Cases(p, nrm, np.zeros(3), texel, light)
    keep = facing & (formulas.dot(c.normal, V) < 0)  # a tilt that turns a facing normal away: untilt it
    texel[keep] = 0.5, 0.5, 1.0
    return Cases(p, nrm, np.zeros(3), texel, light)


def _texels(tilt: np.ndarray) -> np.ndarray:
    """Normal-map texels for tilted normals; multiples of 1/1024 are exact in the fp16 a lowp
    sampler may return."""
    return np.round((formulas.unit(tilt) + 1) / 2 * 1024) / 1024


def texel_moved(c: Cases, seed: int = 44) -> Cases:
    """``c`` with every case's normal-map texel tilted anew (so ``normal`` moves and nothing else):
    the run that alone may show a region never uses ``normal``."""
    rng = np.random.default_rng(seed)
    tilt = np.concatenate([rng.uniform(-0.4, 0.4, (len(c.texel), 2)), np.ones((len(c.texel), 1))], 1)
    return dataclasses.replace(c, texel=_texels(tilt))


def scene(c: Cases) -> behaviour.Scene:
    """What the region has at hand on ``c``, for the behaviour's search."""
    return behaviour.Scene(
        formulas.unit(c.position - c.camera),
        c.normal,
        c.world_normal,
        formulas.unit(c.position - c.light),
        skybox_matrices(),
        np.linalg.norm(c.position - c.camera, axis=1),
    )


def inputs(c: Cases, skybox: np.ndarray) -> Inputs:
    n = len(c.position)
    w = lambda v, last: np.concatenate([v, np.full((n, 1), last)], 1)  # noqa: E731
    T = c.tangent
    uv, h = harness.texel_uv(n)
    nmap = np.zeros((h * WIDTH, 4))
    nmap[:n, :3], nmap[:, 3] = c.texel, 1.0
    return Inputs(
        varyings={
            "world_pos": w(c.position, 1.0),
            "world_normal": w(c.world_normal, 0.0),
            "world_tang": w(T, 0.0),
            "world_bitang": w(np.cross(c.world_normal, T), 0.0),
            "world_light": w(c.light, 1.0),
            "texCoord": uv,
        },
        uniforms={"uViewSkyboxMatrix": tuple(float(x) for x in tf.gl_elements(skybox)), "uCameraPos": (0.0,) * 4},
        textures={
            "uSamplerEnvMap": TextureSpec(direction_cube()),
            "uSamplerNormalMap": TextureSpec(nmap.reshape(h, WIDTH, 4), linear=False),
            "uSamplerTexture": TextureSpec(np.tile([0.5, 0.5, 0.5, 1.0], (2, 2, 1)), linear=False),
        },
    )


def _rot(m: np.ndarray, v: np.ndarray) -> np.ndarray:
    return v @ m[:3, :3].astype(np.float64).T


def directions(c: Cases, m: np.ndarray) -> dict[str, list[np.ndarray]]:
    """The right lookup direction ("") and each known mistake's (several spellings each)."""
    I = formulas.unit(c.position - c.camera)
    r = formulas.reflect(I, c.normal)
    mt = m.T
    return {
        "": [_rot(m, r)],
        "incident vector reversed": [_rot(m, -r)],
        "skybox rotation ignored": [r],
        "skybox rotation applied twice": [_rot(m, _rot(m, r))],
        "skybox rotation inverted": [_rot(mt, r)],
        "normal used as the lookup direction": [_rot(m, c.normal), c.normal],
        # the catalogue's words ("what is behind it, like glass") say I, camera to surface: a
        # lookup of V, towards the camera, is another mistake, for the search to say
        "view vector used as the lookup direction": [_rot(m, I), I],
    }


def weights(c: Cases) -> dict[str, np.ndarray]:
    V = formulas.unit(c.camera - c.position)
    vn = np.clip(formulas.dot(V, c.normal), 0.0, 1.0)
    return {"": 1 - vn, "no Fresnel-like factor": np.ones_like(vn), "reflection weight inverted": vn}


def _angle(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = formulas.dot(formulas.unit(got), formulas.unit(want))
    return np.nan_to_num(np.arccos(np.clip(cos, -1, 1)), nan=np.pi)


def judge(
    runs: dict[str, np.ndarray], c: Cases, known: set[str], moved: dict[str, np.ndarray] | None = None
) -> Finding:
    """``runs``: skybox label -> (N, 4) outputs. Direction and weight are judged apart;
    ``known``: the catalogue's mistakes' names (the only ones named); ``moved``: input name ->
    outputs with that input moved, under the first skybox (the behaviour's claims of use)."""
    mats = skybox_matrices()
    w_right = weights(c)[""]
    measurable = w_right > 0.05  # a direction is only seen where the reflection has weight
    dir_err: dict[str, list[np.ndarray]] = {}
    w_err: dict[str, list[np.ndarray]] = {}
    nonfinite = 0
    failing: dict[str, int] = {}
    for label, out in runs.items():
        rgb = out[:, :3].astype(np.float64)
        nonfinite += int((~np.isfinite(rgb)).any(axis=1).sum())
        length = np.nan_to_num(np.linalg.norm(rgb, axis=1), nan=np.inf)
        for name, preds in directions(c, mats[label]).items():
            e = np.min([_angle(rgb, p) for p in preds], axis=0) / ANGLE
            dir_err.setdefault(name, []).append(np.where(measurable, e, 0.0))
        for name, want in weights(c).items():
            w_err.setdefault(name, []).append(np.abs(length - want) / WEIGHT)
        failing[label] = int(np.sum((dir_err[""][-1] > 1) | (w_err[""][-1] > 1)))
    d = {k: np.max(v, axis=0) for k, v in dir_err.items()}
    w = {k: np.max(v, axis=0) for k, v in w_err.items()}
    d_right, w_right_err = d.pop(""), w.pop("")
    ok = (d_right <= 1) & (w_right_err <= 1)
    if ok.all() and nonfinite == 0:
        return Finding(True, 1.0)
    zero = all(np.nan_to_num(np.abs(o[:, :3]), nan=1.0).max() < 1e-4 for o in runs.values())
    causes: list[str] = []
    if zero:
        causes += ["no reflection"] if "no reflection" in known else []
    else:
        dc = best_cause(d, measurable, float(np.mean(d_right[measurable] <= 1)), known)
        wc = best_cause(w, np.ones(len(ok), bool), float(np.mean(w_right_err <= 1)), known)
        causes += [x for x in (dc, wc) if x]
    label = max(failing, key=lambda k: failing[k])
    out, m = runs[label], mats[label]
    bad = np.flatnonzero(~ok & measurable) if (~ok & measurable).any() else np.flatnonzero(~ok)
    i = int(bad[np.argmax(np.maximum(d_right, w_right_err)[bad])])
    rgb = out[i, :3].astype(np.float64)
    length = float(np.linalg.norm(rgb)) if np.isfinite(rgb).all() else float("nan")
    want = formulas.unit(directions(c, m)[""][0][i])
    if not np.isfinite(length):
        got = f"colReflected = {fmt(out[i])} (not a number)"
    elif length <= 1e-4:
        got = "colReflected = 0 (nothing is looked up)"
    else:
        got = f"looks up {fmt(rgb / length)} with weight {length:.3g}"
    example = Counterexample(
        f"world_pos = {fmt(c.position[i])}, normal = {fmt(c.normal[i])} (world_normal {fmt(c.world_normal[i])}), "
        f"uCameraPos = (0, 0, 0), {label}",
        got,
        f"looks up {fmt(want)} with weight {weights(c)[''][i]:.3g}",
    )
    share = float(ok.mean())
    said = None
    if not causes:
        said = behaviour.describe(runs, scene(c), WEIGHT, moved)
    return Finding(
        False,
        share,
        causes[0] if causes else None,
        tuple(causes[1:]),
        counterexample=example,
        nonfinite=nonfinite,
        behaviour=said,
    )


def probe(ctx: moderngl.Context, source: ShaderSource, exercise: Exercise) -> Finding:
    """Run ``source`` (the student's region with its capture line) on the cases and judge it."""
    c = cases()
    mats = skybox_matrices()
    first = next(iter(mats.values()))
    sets = [inputs(c, m) for m in mats.values()] + [inputs(texel_moved(c), first)]
    *outs, moved = harness.run(ctx, source, sets, exercise)
    return judge(dict(zip(mats, outs)), c, harness.known_names(exercise), {behaviour.TEXEL: moved})


def grade(bench: Workbench, regions: RegionMap, task: Task) -> TaskResult:
    """The test's entry point: the renders decide, :func:`probe` explains them."""
    return rendered.grade(bench, regions, task, rendered.Probe(CAPTURE, probe))
