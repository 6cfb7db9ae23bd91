#!/usr/bin/env bash
# Build the documentation site into site/ from freshly generated outputs.
#   0. installs the package with the `docs` extra into .venv when needed (scripts/_env.sh: the
#      first time takes a few minutes, later runs skip it),
#   1. runs `csmisspec reproduce` into docs/reproduction/generated/ (options from
#      CSMISSPEC_DOCS_REPRODUCE_ARGS; default none: the paper's full setting, seconds),
#   2. reruns the tutorial's gridworld example into docs/tutorial/generated/,
#   3. mkdocs build --strict.
# Each step prints a line as it starts. Open site/index.html afterwards: it works from the file
# system, with no network.
# Usage: bash scripts/build_docs.sh [extra mkdocs build options]
set -euo pipefail
source "$(dirname "$0")/_env.sh" "docs"
PY=.venv/bin/python
export MPLBACKEND=Agg
say() { echo "build_docs.sh: $*" >&2; }
rm -rf docs/reproduction/generated docs/tutorial/generated
say "[1/3] reproducing the paper into docs/reproduction/generated/ ..."
"$PY" - <<'PYEOF'
import importlib.util, os, sys
spec = importlib.util.spec_from_file_location("hook", "docs/hooks/reproduction.py")
hook = importlib.util.module_from_spec(spec)
spec.loader.exec_module(hook)
if not hook.generate(args=os.environ.get("CSMISSPEC_DOCS_REPRODUCE_ARGS", "")):
    sys.exit("build_docs.sh: this package has no `csmisspec reproduce` command")
print("build_docs.sh: [2/3] the tutorial's gridworld example into docs/tutorial/generated/ ...",
      file=sys.stderr, flush=True)
hook.run_tutorial_example()
PYEOF
say "[3/3] mkdocs build --strict ..."
NO_MKDOCS_2_WARNING=1 "$PY" -m mkdocs build --strict "$@"
echo "built: $(pwd)/site/index.html"
