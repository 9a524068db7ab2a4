#!/usr/bin/env bash
# Build the documentation site (strict: warnings are errors) into site/.
#   docs/build.sh            build from the stored (executed) notebooks
#   docs/build.sh --execute  first re-execute every notebook with nbclient and store its outputs
# Needs the docs extra: pip install -e ".[docs]".
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python}"
export PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}" OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
if [[ "${1:-}" == "--execute" ]]; then
    MPLBACKEND=module://matplotlib_inline.backend_inline "$PY" docs/execute_notebooks.py
fi
"$PY" -m mkdocs build --strict --site-dir "${SITE_DIR:-site}"
