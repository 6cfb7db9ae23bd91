#!/usr/bin/env bash
# Build the documentation site into site/ from freshly generated outputs.
#   1. runs `csmisspec reproduce` into docs/reproduction/generated/ (options from
#      CSMISSPEC_DOCS_REPRODUCE_ARGS; default none: the paper's full setting, seconds),
#   2. reruns the tutorial's gridworld example into docs/tutorial/generated/,
#   3. mkdocs build --strict.
# Open site/index.html afterwards: it works from the file system, with no network.
# Usage: bash scripts/build_docs.sh [extra mkdocs build options]
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
export MPLBACKEND=Agg
rm -rf docs/reproduction/generated docs/tutorial/generated
"$PY" - <<'PYEOF'
import importlib.util, os, sys
spec = importlib.util.spec_from_file_location("hook", "docs/hooks/reproduction.py")
hook = importlib.util.module_from_spec(spec)
spec.loader.exec_module(hook)
if not hook.generate(args=os.environ.get("CSMISSPEC_DOCS_REPRODUCE_ARGS", "")):
    sys.exit("build_docs.sh: this package has no `csmisspec reproduce` command")
hook.run_tutorial_example()
PYEOF
NO_MKDOCS_2_WARNING=1 "$PY" -m mkdocs build --strict "$@"
echo "built: $(pwd)/site/index.html"
