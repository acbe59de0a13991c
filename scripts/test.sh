#!/usr/bin/env bash
# The test suite: lint, then every test (slow closed-loop ones included). Extra args go to pytest.
source "$(dirname "$0")/_venv.sh"
ruff check .
python -m pytest -q "$@"
