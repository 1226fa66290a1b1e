#!/bin/bash
# scripts/blur_probe (issue 13): its PNG and slope helpers against known values, then end to end
# with a 30-epoch net on the built-in example frame, and its bad-usage errors.
# usage: blur_probe_test.sh CODEDVO SOURCE_DIR SHARED_DIR; exit 77 (skip) without the CodedVO bank.
set -euo pipefail
codedvo=$1
probe=$2/scripts/blur_probe
bank=$3/reference/codedvo/phasecam-psfs-27.npy
[ -f "$bank" ] || { echo "skipped: the CodedVO bank $bank is not there"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# 1. A written plane reads back at its depth; the slope is 1 for predictions that follow the
# planes, 0 for flat ones and 0.5 for the square root of the depth.
python3 - "$probe" "$work/plane.png" <<'PY' || fail "helpers"
import importlib.machinery, importlib.util, math, sys
loader = importlib.machinery.SourceFileLoader("blur_probe", sys.argv[1])
spec = importlib.util.spec_from_loader("blur_probe", loader)
probe = importlib.util.module_from_spec(spec)
loader.exec_module(probe)
probe.write_gray16(sys.argv[2], 7, 5, 6500)
width, height, values = probe.read_gray16(sys.argv[2])
assert (width, height) == (7, 5) and set(values) == {6500}, (width, height, set(values))
assert probe.png_size(sys.argv[2]) == (7, 5)
depths = [0.6, 1.3, 3.0]
assert abs(probe.slope(depths, depths) - 1) < 1e-12
assert abs(probe.slope(depths, [2.0] * 3)) < 1e-12
assert abs(probe.slope(depths, [math.sqrt(d) for d in depths]) - 0.5) < 1e-12
PY

# 2. End to end: one row per plane, a finite slope, and coded images that differ between planes.
"$codedvo" example --out "$work/seq" --width 64 --height 48 > /dev/null
"$codedvo" code --dataset "$work/seq" --bank "$bank" --quiet > /dev/null
"$codedvo" train --data "$work/seq" --out "$work/run" --input coded --width 4 --epochs 30 \
  --batch 1 --lr 1e-2 --seed 1 --threads 1 --quiet > /dev/null
out=$("$probe" "$codedvo" "$work/run/last.pt" "$work/seq" --bank "$bank" --frames 1 \
  --depths 0.7,1.6,4.5 --work "$work/probe")
echo "$out"
[ "$(grep -cE '^ +[0-9.]+ m +[0-9.]+ m +\[[0-9.]+, [0-9.]+\]$' <<< "$out")" -eq 3 ] ||
  fail "expected three plane rows"
grep -qE '^ +0\.70 m +0\.00 m' <<< "$out" &&
  fail "the net predicts no depth: a test that cannot fail"
grep -qE '^slope of log\(prediction\) on log\(plane depth\): -?[0-9]+\.[0-9]{2} ' <<< "$out" ||
  fail "no slope line"
coded=Codedphasecam-27Linear/000000.png
cmp -s "$work/probe/plane_0.7/$coded" "$work/probe/plane_4.5/$coded" &&
  fail "the planes at 0.7 m and 4.5 m gave the same coded image"

# 3. Bad usage: a non-zero exit and a message that names the problem.
expect_error() {
  local pattern=$1
  shift
  local message
  if message=$("$probe" "$@" 2>&1); then fail "accepted: $*"; fi
  grep -q -- "$pattern" <<< "$message" || fail "'$message' does not say '$pattern'"
}
expect_error "is not a comma-separated list" "$codedvo" "$work/run/last.pt" "$work/seq" --depths 1,x
expect_error "two or more depths" "$codedvo" "$work/run/last.pt" "$work/seq" --depths 1
expect_error "no rgb/\*.png frames" "$codedvo" "$work/run/last.pt" "$work/run"
expect_error "predict failed" "$codedvo" "$work/seq/rgb/000000.png" "$work/seq" --bank "$bank"
echo "blur_probe: all checks passed"
