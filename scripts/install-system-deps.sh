#!/usr/bin/env bash
# Install the system libraries vc10 needs where they are missing (Debian/Ubuntu, as root or with
# sudo): Mesa's EGL and llvmpipe (a CPU rasterizer; no GPU or display needed).
# Optional: VC10_WITH_CHROMIUM=1 also installs Chromium (the HTML-report test), VC10_WITH_GLSLANG=1
# glslang-tools (the grader's WebGL check).
set -euo pipefail
# ldconfig lives in /sbin, which a non-root user's PATH on Debian lacks.
export PATH="$PATH:/usr/sbin:/sbin"

need=()
ldconfig -p | grep -q 'libEGL.so.1' || need+=(libegl1)
compgen -G '/usr/share/glvnd/egl_vendor.d/*mesa*.json' >/dev/null || need+=(libegl-mesa0)
compgen -G '/usr/lib/*/dri/swrast_dri.so' >/dev/null || compgen -G '/usr/lib/dri/swrast_dri.so' >/dev/null \
  || need+=(libgl1-mesa-dri)
ldconfig -p | grep -q 'libGL.so.1' || need+=(libgl1)
# python3 -m venv needs ensurepip (Debian's python3-venv); npm installs gl-matrix for the tangent task.
if command -v python3 >/dev/null 2>&1 && ! python3 -c 'import ensurepip' >/dev/null 2>&1; then
  need+=(python3-venv)
fi
command -v npm >/dev/null 2>&1 || need+=(npm)
if [ "${VC10_WITH_CHROMIUM:-0}" = 1 ] && ! command -v chromium >/dev/null 2>&1; then
  need+=(chromium)
fi
if [ "${VC10_WITH_GLSLANG:-0}" = 1 ] && ! command -v glslangValidator >/dev/null 2>&1; then
  need+=(glslang-tools)
fi

if [ ${#need[@]} -eq 0 ]; then
  echo "system packages: all present"
  exit 0
fi
echo "system packages: installing ${need[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${need[@]}"
