#!/usr/bin/env bash
# Make (or update) the development environment of one supported Blender: scripts/venv.sh [5.3|5.2|4.5]
#
# Each version has its own virtual environment (.venv for 5.3, the current release; .venv-5.2, .venv-4.5) made
# from its own pinned requirements (requirements/blender-<version>.txt) with the Python that Blender version
# runs: 3.13 for 5.2 and 5.3, 3.11 for 4.5. The interpreter is found on the PATH (python3.13, python3.11) or
# under pyenv's versions folder, where these machines keep 3.13. Prints the environment's folder.
set -euo pipefail
cd "$(dirname "$0")/.."
version="${1:-5.3}"
case "$version" in
  5.3) python=3.13 venv=.venv ;;
  5.2) python=3.13 venv=.venv-5.2 ;;
  4.5) python=3.11 venv=.venv-4.5 ;;
  *) echo "error: unsupported Blender version '$version'; versions: 5.3, 5.2, 4.5" >&2; exit 2 ;;
esac

find_python() {
  local want="python$1"
  if command -v "$want" >/dev/null 2>&1 && "$want" -c "" >/dev/null 2>&1; then
    command -v "$want"; return
  fi
  local root
  root="$(pyenv root 2>/dev/null || echo "$HOME/.pyenv")"
  for candidate in "$root"/versions/"$1"*/bin/"$want"; do
    if [ -x "$candidate" ]; then echo "$candidate"; return; fi
  done
  echo "error: no Python $1 found (on the PATH as $want, or under $root/versions/); Blender $version needs it" >&2
  exit 1
}

if [ ! -x "$venv/bin/python" ]; then
  "$(find_python "$python")" -m venv "$venv" >&2
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check -r "requirements/blender-$version.txt" >&2
echo "$venv"
