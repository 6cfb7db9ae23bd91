#!/usr/bin/env bash
# Look at the built site in a real browser: headless Chromium screenshots of key pages, read
# from the file system (file://) with the network off, as a reader without a server would.
#   bash scripts/screenshot_docs.sh [SITE_DIR] [OUT_DIR]      (defaults: site/, screenshots/)
# Needs Debian's chromium (apt-get install -y chromium). Build first: bash scripts/build_docs.sh
# Also writes OUT_DIR/report.txt: per page, whether KaTeX rendered its math (no raw \( left),
# and every <img> of the rendered DOM (Chromium --dump-dom) with whether its file is in the site.
set -euo pipefail
cd "$(dirname "$0")/.."
SITE=$(realpath "${1:-site}")
OUT=$(realpath -m "${2:-screenshots}")
BROWSER=${CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}
[ -n "$BROWSER" ] || { echo "chromium not found: apt-get install -y chromium" >&2; exit 1; }
[ -f "$SITE/index.html" ] || { echo "no $SITE/index.html: build the site first" >&2; exit 1; }
mkdir -p "$OUT"
PAGES=(
  "index.html:home"
  "tutorial/gridworld.html:tutorial-gridworld"
  "explanation/symmetry.html:explanation-symmetry"
  "explanation/classification.html:explanation-classification"
  "reproduction/index.html:reproduction"
  "reference/choices.html:reference-choices"
)
run() {  # run URL ARGS...: one headless Chromium with a throwaway profile and no network
  local url=$1; shift
  local profile; profile=$(mktemp -d)
  "$BROWSER" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --allow-file-access-from-files --hide-scrollbars --proxy-server="127.0.0.1:9" \
    --user-data-dir="$profile" --virtual-time-budget=4000 "$@" "$url" 2>/dev/null
  rm -rf "$profile"
}
: > "$OUT/report.txt"
for entry in "${PAGES[@]}"; do
  page=${entry%%:*}; name=${entry##*:}
  url="file://$SITE/$page"
  run "$url" --window-size=1280,1600 --screenshot="$OUT/$name.png" > /dev/null
  dom=$(run "$url" --window-size=1280,1600 --dump-dom)
  katex=$({ grep -o 'class="katex"' <<< "$dom" || true; } | wc -l)
  raw=$({ grep -o 'class="arithmatex">\\(' <<< "$dom" || true; } | wc -l)
  imgs=$({ grep -o '<img [^>]*src="[^"]*"' <<< "$dom" || true; } | sed 's/.*src="\([^"]*\)"/\1/' | sort -u)
  {
    echo "== $page -> $name.png"
    echo "   KaTeX-rendered formulas: $katex; unrendered math spans: $raw"
    while IFS= read -r src; do
      [ -n "$src" ] || continue
      if [ -f "$(dirname "$SITE/$page")/$src" ]; then echo "   img ok      $src"
      else echo "   img MISSING $src"; fi
    done <<< "$imgs"
  } >> "$OUT/report.txt"
done
cat "$OUT/report.txt"
echo "screenshots in $OUT"
