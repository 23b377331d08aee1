#!/usr/bin/env bash
# Check setup.sh and run_autograder the way Gradescope uses them, in a clean root file system:
# a minimal Debian 12 made by debootstrap (Gradescope's default image is Ubuntu 22.04; no Ubuntu
# archive or container registry is reachable from vc10's machines, and the two share the steps
# that matter: apt-get, python3-venv, pip, npm). As root:
#
#     bash scripts/gradescope/test_setup.sh [ROOT]        (default ROOT: /var/tmp/vc10root)
#
# Lays out /autograder as Gradescope does (source/ = the autograder zip: setup.sh, run_autograder,
# vc10/ = this source tree, exercise/ = the course's folder when ../shared/exercise exists;
# submission/ = a student's exercise folder), runs setup.sh, then run_autograder, and checks that
# results.json is valid and scores the corpus submission as expected.
set -euo pipefail
ROOT="${1:-/var/tmp/vc10root}"
REPO="$(cd "$(dirname "$0")/../.." && pwd)"
[ "$(id -u)" -eq 0 ] || { echo "test_setup.sh: run as root (debootstrap, chroot)"; exit 2; }
if [ ! -x "$ROOT/usr/bin/apt-get" ]; then
  command -v debootstrap >/dev/null || apt-get install -y -qq debootstrap
  debootstrap --variant=minbase bookworm "$ROOT" http://deb.debian.org/debian
fi
cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
# This machine reaches the registries through an egress proxy with its own certificate authority:
# carry the authority into the root (ca-certificates, which setup.sh's apt-get brings, adds it to
# the bundle) and point pip and npm at the bundle, as the host does.
mkdir -p "$ROOT/usr/local/share/ca-certificates"
cp /usr/local/share/ca-certificates/*.crt "$ROOT/usr/local/share/ca-certificates/" 2>/dev/null || true
NET_ENV=(PIP_CERT=/etc/ssl/certs/ca-certificates.crt NODE_EXTRA_CA_CERTS=/etc/ssl/certs/ca-certificates.crt
         REQUESTS_CA_BUNDLE=/etc/ssl/certs/ca-certificates.crt SSL_CERT_FILE=/etc/ssl/certs/ca-certificates.crt)
rm -rf "$ROOT/autograder"
mkdir -p "$ROOT/autograder/source/vc10" "$ROOT/autograder/submission" "$ROOT/autograder/results"
cp "$REPO/scripts/gradescope/setup.sh" "$REPO/scripts/gradescope/run_autograder" "$ROOT/autograder/source/"
git -C "$REPO" archive HEAD | tar -x -C "$ROOT/autograder/source/vc10"
if [ -d "$REPO/../shared/exercise" ]; then
  cp -r "$REPO/../shared/exercise" "$ROOT/autograder/source/exercise"
  rm -rf "$ROOT/autograder/source/exercise/browser"
fi
cp -r "$REPO/tests/submissions/bad_skybox_ignored/." "$ROOT/autograder/submission/"

mounted=()
for fs in proc sys dev; do
  mkdir -p "$ROOT/$fs"
  if mount --bind "/$fs" "$ROOT/$fs" 2>/dev/null; then mounted+=("$ROOT/$fs"); fi
done
cleanup() { for m in "${mounted[@]}"; do umount -l "$m" 2>/dev/null || true; done; }
trap cleanup EXIT

chroot "$ROOT" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin sh -c \
  'command -v update-ca-certificates >/dev/null && update-ca-certificates >/dev/null || true'
chroot "$ROOT" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root "${NET_ENV[@]}" bash -c \
  'cd /autograder/source && bash setup.sh'
chroot "$ROOT" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root bash -c \
  'cd /autograder/source && bash run_autograder'
chroot "$ROOT" /opt/vc10/bin/python - <<'PY'
import json
from vc10.grading import gradescope
data = json.load(open("/autograder/results/results.json"))
problems = gradescope.validate(data)
assert not problems, problems
status = {t["name"]: t["status"] for t in data["tests"]}
print("score", data["score"], status)
assert data["score"] == 75 and status["Task 4: Reflection"] == "failed", data["output"]
assert status["Task 3: Tangents (JavaScript)"] == "passed", "gl-matrix from setup.sh's npm install"
print("test_setup.sh: setup.sh and run_autograder work in a clean root")
PY
