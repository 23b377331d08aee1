"""Task 1's picture: a Phong function shading a sphere under the exercise's light and camera.

The student's ``computeDiffuseSpecIntens`` runs in the probe's harness (beside the probe's own
cases, ``vc10.grading.checks.phong``) once per pixel of a sphere seen from the eye-space origin, as the course page sees the baubles; the solution's is the
float64 formula. Both are lit as the solution's ``main`` lights a grey texel (ambient 0.3, diffuse
0.9, specular 0.5), so a highlight too broad, or a lit back, shows as it would on the page. The
specular against the angle between R and V, theirs and the solution's, comes from the probe's
own cases.
"""

from __future__ import annotations

import numpy as np

from vc10.exercise import formulas
from vc10.grading.probes.function import PhongCases

SIDE = 128  # pixels
CENTRE = np.array([0.0, 0.0, -60.0])  # a bauble in front of the page's camera
RADIUS = 20.0
LIGHT = np.array([20.0, 15.0, -40.0])  # the page's light in eye space (world_light)
GREY = 0.75
BACKGROUND = 0.12


def sphere_cases(side: int = SIDE) -> tuple[PhongCases, np.ndarray]:
    """One case per pixel (row 0 at the top), and which pixels the sphere covers."""
    s = (np.arange(side) + 0.5) / side * 2 - 1
    y, x = np.meshgrid(-s, s, indexing="ij")
    inside = x * x + y * y < 1
    z = np.sqrt(np.clip(1 - x * x - y * y, 0, 1))
    normal = np.stack([x, y, z], -1).reshape(-1, 3)
    position = CENTRE + RADIUS * normal
    n = side * side
    cases = PhongCases(
        position=position,
        normal=normal,
        camera=np.zeros((n, 3)),
        light=np.tile(LIGHT, (n, 1)),
        kind=np.array(["sphere"] * n, dtype=object),
    )
    return cases, inside.reshape(-1)


def shade(ds: np.ndarray, inside: np.ndarray, side: int = SIDE) -> np.ndarray:
    """(side, side, 4) uint8: a grey texel lit by (diffuse, specular) where the sphere is."""
    with np.errstate(invalid="ignore"):
        v = GREY * (formulas.AMBIENT + formulas.DIFFUSE * ds[:, 0] + formulas.SPECULAR * ds[:, 1])
    v = np.where(np.isfinite(v), v, 0.0)  # NaN shows black, as the canvas shows it
    v = np.where(inside, v, BACKGROUND)
    rgb = np.clip(np.round(np.repeat(v[:, None], 3, 1) * 255), 0, 255).astype(np.uint8)
    return np.concatenate([rgb, np.full((len(v), 1), 255, np.uint8)], 1).reshape(side, side, 4)


def pictures(theirs: np.ndarray, exponent: float) -> tuple[np.ndarray, np.ndarray]:
    """(the solution's sphere, the student's) from the student's (diffuse, specular) on
    :func:`sphere_cases` (the probe runs them beside its own cases: one program for all)."""
    cases, inside = sphere_cases()
    ours = formulas.phong_at(cases.position, cases.normal, cases.camera, cases.light, exponent)
    return shade(ours, inside), shade(theirs.astype(np.float64), inside)


def specular_curve(
    out: np.ndarray, cases: PhongCases, exponent: float, found: np.ndarray | None = None, limit: float = 40.0
) -> list[tuple[float, ...]]:
    """(angle between R and V in degrees, the student's specular, the solution's[, ``found``'s: the
    formula the feedback found for the specular]) on the probe's cases within ``limit`` degrees,
    sorted by angle: the plot beside the spheres."""
    N = formulas.unit(cases.normal)
    L, V = formulas.unit(cases.light - cases.position), formulas.unit(cases.camera - cases.position)
    R = 2 * formulas.dot(N, L)[:, None] * N - L
    angle = np.degrees(np.arccos(np.clip(formulas.dot(R, V), -1, 1)))
    ref = formulas.phong(N, L, V, exponent)[:, 1]
    use = (angle <= limit) & np.isfinite(out[:, 1])
    order = np.argsort(angle[use])
    a, s, r = angle[use][order], out[:, 1][use][order].astype(np.float64), ref[use][order]
    rows = [(round(float(x), 2), round(float(y), 4), round(float(z), 4)) for x, y, z in zip(a, s, r)]
    if found is None:
        return list(rows)
    f = np.nan_to_num(found[use][order].astype(np.float64), nan=0.0)
    return [(*row, round(float(v), 4)) for row, v in zip(rows, f)]
