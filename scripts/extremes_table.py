#!/usr/bin/env python3
"""Print the extremes table of docs/extremes.md (what this driver's GLSL and float64 give).

python scripts/extremes_table.py   # paste the table into docs/extremes.md
"""

from __future__ import annotations

import tempfile
import warnings
from pathlib import Path

import numpy as np

import vc10
from vc10.study import analytic
from vc10.study import extremes as X


def fmt(v) -> str:
    return np.array2string(np.asarray(v, float), precision=4, separator=", ")


def main() -> None:
    warnings.simplefilter("ignore")
    ctx = vc10.create_context()
    info = vc10.context_info(ctx)
    r = vc10.Renderer(ctx)
    print(f"Measured with {info.renderer}, {info.version}.\n")
    print("| case | GLSL float32 | float64 reference | NaN? |\n| --- | --- | --- | --- |")
    for sh in (0, 1, 50, 1e4, 1e6):
        c = X.shininess_case(ctx, sh)
        print(
            f"| shininess {sh:g}, 2304 probe cases | max abs error {c['max_abs_error']:.3g} | exact | "
            f"GLSL {c['nan_glsl']}, float64 {c['nan_float64']} |"
        )
    rows = [
        ("N.L exactly 0", ((0, 0, 0), (0, 0, 1), (0, 3, 4), (5, 0, 0))),
        ("N.L = -2e-5", ((0, 0, 0), (0, 0, 1), (0, 3, 4), (5, 0, -1e-4))),
        ("light on the surface point", ((1, 2, 3), (0, 0, 1), (0, 3, 4), (1, 2, 3))),
        ("zero-length normal", ((0, 0, 0), (0, 0, 0), (0, 3, 4), (5, 0, 1))),
        ("grazing view (V.N = 2e-5)", ((0, 0, 0), (0, 0, 1), (5, 0, 1e-4), (0, 3, 4))),
        ("shininess 0 with R = V", ((0, 0, 0), (0, 0, 1), (0, 3, 4), (0, -3, 4))),
    ]
    for label, args in rows:
        sh = 0.0 if "shininess 0" in label else 50.0
        g, ref = X.single(ctx, *args, sh)
        print(
            f"| {label} (diffuse, specular) | {fmt(g)} | {fmt(ref)} | "
            f"{'float64 only' if np.isnan(ref).any() and np.isfinite(g).all() else 'no'} |"
        )
    g = X.expression(ctx, "vec4(pow(a.x, 2.0), pow(a.x, 0.5), pow(a.x, 0.0), 1.0)", np.array([[-0.5, 0, 0]]))[0]
    print(
        f"| pow(-0.5, 2), pow(-0.5, 0.5), pow(-0.5, 0) (undefined in GLSL) | {fmt(g[:3])} | "
        f"{fmt([0.25, np.nan, 1.0])} | pow(-0.5, 0.5) |"
    )
    print(
        f"| normalize(vec3(0)) | {fmt(X.expression(ctx, 'vec4(normalize(a), 1.0)', np.zeros((1, 3)))[0, :3])} | "
        "NaN | yes |"
    )
    for s in (1e-6, 1e-3, 1e3, 1e6):
        print(f"| coordinates scaled by {s:g}: worst relative error | {X.scaled_case(ctx, s):.2g} | exact | no |")
    d, s = X.random_relative_error(ctx)
    print(f"| random inputs: worst relative error (diffuse, specular) | {d:.2g}, {s:.2g} | exact | no |")
    for near, far in ((1e-4, 1e4), (1e-2, 1e3), (10, 1e5)):
        c = X.depth_precision(r, vc10.default_scene(size=(300, 225)), near, far)
        print(
            f"| near {near:g}, far {far:g}: bauble pixels changed vs 0.1/100 | {100 * c['changed']:.3f} % | "
            f"(depth precision) | {c['nan']} |"
        )
    with tempfile.TemporaryDirectory() as tmp:
        c = X.tangent_poles(analytic.spheres_obj(Path(tmp) / "s.obj", 16, 32))
    print(
        f"| tangents at UV-sphere poles ({c['pole_vertices']} vertices) | finite {c['finite']}, |T.N| <= "
        f"{c['max_dot_tn']:.1g}, length {c['min_len']:.3f}-{c['max_len']:.3f} | analytic frame | no |"
    )
    r.release()
    ctx.release()


if __name__ == "__main__":
    main()
