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
exec "$venv/bin/python" -m pytest "$@"
