# Shared by scripts/reproduce, scripts/test and scripts/build_docs.sh: make (or reuse) the
# project's virtual environment in .venv and install the package with the extras named in $1
# (comma-separated, may be empty).
#
# It installs only when needed. .venv/.csmisspec-installed records the SHA-256 of pyproject.toml
# (first line) and the extras installed under it (one a line); pip runs only when .venv is
# missing, pyproject.toml changed since (its hash differs), or the extras asked for were never
# installed under that hash. CSMISSPEC_REINSTALL=1 forces an install.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
python="${PYTHON:-python3}"
extras="${1:-}"
stamp=.venv/.csmisspec-installed
if [ ! -x .venv/bin/python ]; then
  echo "${0##*/}: creating the virtual environment in .venv ..." >&2
  "$python" -m venv .venv
  .venv/bin/python -m pip install --quiet --disable-pip-version-check --upgrade pip
  rm -f "$stamp"
fi
hash="$(.venv/bin/python -c 'import hashlib,sys; print(hashlib.sha256(open(sys.argv[1],"rb").read()).hexdigest())' pyproject.toml)"
key="${extras:-core}"
if [ "${CSMISSPEC_REINSTALL:-0}" != 1 ] && [ -f "$stamp" ] \
    && [ "$(head -n 1 "$stamp")" = "$hash" ] && tail -n +2 "$stamp" | grep -qxF "$key"; then
  return 0 2>/dev/null || exit 0
fi
target="."
[ -n "$extras" ] && target=".[$extras]"
echo "${0##*/}: installing $target into .venv (pyproject.toml new or changed; the first time takes a few minutes) ..." >&2
# setuptools' informational note on editable installs with a package-dir mapping (proofs/ ships
# as csmisspec_theory.proofs) is not a problem; keep it out of the output.
PYTHONWARNINGS="ignore:Editable installation" \
  .venv/bin/python -m pip install --quiet --disable-pip-version-check -e "$target"
if [ -f "$stamp" ] && [ "$(head -n 1 "$stamp")" = "$hash" ]; then
  echo "$key" >> "$stamp"
else
  printf '%s\n%s\n' "$hash" "$key" > "$stamp"
fi
echo "${0##*/}: installed." >&2
