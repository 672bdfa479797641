#!/usr/bin/env bash
# Run the test suite on one supported Blender: scripts/suite.sh [5.3|5.2|4.5] [--fast] [pytest arguments...]
# (no version: 5.3; --fast: the fast tier of tests/conftest.py, the edit loop). Its environment comes from
# scripts/venv.sh, made or updated first, so the same suite runs unchanged on each version.
set -euo pipefail
cd "$(dirname "$0")/.."
version=5.3
if [[ "${1:-}" =~ ^[0-9]+\.[0-9]+$ ]]; then
  version="$1"
  shift
fi
venv="$(scripts/venv.sh "$version")"
# Two processes (pytest-xdist, a test file each at a time): most of a test's time is one core's work, so two share
# the machine's cores. URP_TEST_WORKERS=0 (or -n 0) runs in this process; the fast tier always does.
workers=("-n" "${URP_TEST_WORKERS:-2}" "--dist" "loadfile")
for arg in "$@"; do
  case "$arg" in --fast|-n|-n[0-9]*|--numprocesses*) workers=() ;; esac
done
exec "$venv/bin/python" -m pytest "${workers[@]}" "$@"
