#!/usr/bin/env bash
# Gradescope autograder image set-up: runs once when the autograder is built (Ubuntu, as root).
# `vc10 gradescope build --assets DIR --out autograder.zip` writes the zip this file comes in:
# setup.sh, run_autograder, wheels/vc10-*.whl, exercise/ (the course's assets), and rubric.toml
# and exercise.py where given. Upload that zip as it is.
#
# VC10_PREFIX (default /opt/vc10) and VC10_SKIP_APT=1 let a test lay it out in a scratch root.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
PREFIX="${VC10_PREFIX:-/opt/vc10}"
if [ "${VC10_SKIP_APT:-0}" != 1 ]; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    python3 python3-pip python3-venv libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 glslang-tools npm
fi
python3 -m venv "$PREFIX"
WHEEL="$(ls "$HERE"/wheels/vc10-*.whl 2>/dev/null | head -n 1 || true)"
"$PREFIX/bin/pip" install -q --disable-pip-version-check "${WHEEL:-${VC10_SOURCE:-$HERE/vc10}}"
# Chromium, whose WebGL decides what the course page compiles (rubric webgl = "page"): Playwright's
# own build on Gradescope's Ubuntu (its apt chromium is a snap); run_autograder points
# VC10_CHROMIUM at it. Where it cannot be installed, vc10's own WebGL rules judge, and say so.
if [ "${VC10_SKIP_APT:-0}" != 1 ]; then
  if "$PREFIX/bin/pip" install -q --disable-pip-version-check "playwright>=1.40" \
      && "$PREFIX/bin/python" -m playwright install --with-deps chromium; then
    "$PREFIX/bin/python" -c 'from playwright.sync_api import sync_playwright
p = sync_playwright().start(); print(p.chromium.executable_path); p.stop()' > "$PREFIX/chromium.path" || true
  else
    echo "setup.sh: warning: Chromium could not be installed; vc10's own WebGL rules will judge" >&2
  fi
fi
# The JavaScript tangent task's packages, the versions of vc10's package.json: gl-matrix 2.8.1 (the
# version the course page loads; run_autograder points VC10_GL_MATRIX at it), and jsdom and
# @ungap/structured-clone beside it (the page's browser globals; Playwright's own Node runs them),
# and esbuild (the warm-up grades below bundle jsdom with it for V8's code cache: a faster start).
npm install --no-audit --no-fund --loglevel=error --prefix "$PREFIX/js" \
  @ungap/structured-clone@1.4.0 esbuild@0.28.2 gl-matrix@2.8.1 jsdom@31.3.0
"$PREFIX/bin/vc10" info
# Fill vc10's disk cache (the decoded mesh, textures, cube map and its mip chain), Mesa's shader
# cache and the browser's verdicts (vc10/browser/verdicts.py) now, while the image is built, so that
# the first student's grade is as fast as the hundredth: grade the course solution's shader and the
# template's once, as the account the students' grades run as, with the browser they are judged by
# (a student who hands in the template, or the solution, starts no browser).
CACHE="$PREFIX/cache"
mkdir -p "$CACHE/mesa"  # Mesa's shader cache: made now, so that the grading account owns it too
SANDBOX_USER="${VC10_SANDBOX_USER-nobody}"
ARGS=()
[ -d "$HERE/exercise" ] && ARGS+=(--assets "$HERE/exercise")
[ -f "$HERE/rubric.toml" ] && ARGS+=(--rubric "$HERE/rubric.toml")
[ -f "$HERE/vc10.env" ] && . "$HERE/vc10.env"
[ -n "${VC10_EXERCISE:-}" ] && ARGS+=(--exercise "$VC10_EXERCISE")
if [ -n "$SANDBOX_USER" ] && [ "$(id -u)" -eq 0 ] && id "$SANDBOX_USER" >/dev/null 2>&1; then
  chown -R "$SANDBOX_USER" "$CACHE"
  ARGS+=(--user "$SANDBOX_USER")
fi
[ -z "${VC10_CHROMIUM:-}" ] && [ -s "$PREFIX/chromium.path" ] && export VC10_CHROMIUM="$(cat "$PREFIX/chromium.path")"
SHADERS="$("$PREFIX/bin/python" -c 'from importlib.resources import files; print(files("vc10._shaders"))')"
TEMPLATE="$(ls "$HERE"/warm-up/* 2>/dev/null | head -n 1 || true)"  # the course page's, as students start
for SHADER in "$SHADERS/solution.frag" "${TEMPLATE:-$SHADERS/template.frag}"; do
  VC10_CACHE_DIR="$CACHE" VC10_GL_MATRIX="$PREFIX/js/node_modules/gl-matrix/dist/gl-matrix-min.js" \
    "$PREFIX/bin/vc10" grade "$SHADER" "${ARGS[@]}" --out "$CACHE/warm-up.json" >/dev/null
done
echo "setup.sh: vc10 installed in $PREFIX; caches filled in $CACHE"
