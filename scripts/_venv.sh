# Sourced by the README's commands: create (or reuse) .venv at the repo root with every extra.
# Needs only Python 3.11+, pip and a C compiler. torch is pinned to a CPU build by constraints.txt.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PY="${PYTHON:-$(command -v python3.11 || command -v python3)}"
if [ ! -x .venv/bin/python ]; then
  echo "coni-gym: creating .venv with $PY" >&2
  "$PY" -m venv .venv
fi
# reinstall only when the package metadata or the pins change
STAMP=".venv/.coni-gym-installed"
WANT="$(cat pyproject.toml constraints.txt | sha256sum | cut -d' ' -f1)"
if [ ! -f "$STAMP" ] || [ "$(cat "$STAMP")" != "$WANT" ]; then
  echo "coni-gym: installing the package and all extras into .venv (first run: a few minutes)" >&2
  .venv/bin/python -m pip install --quiet -c constraints.txt -e ".[all]" >&2
  echo "$WANT" > "$STAMP"
fi
export PATH="$ROOT/.venv/bin:$PATH"
