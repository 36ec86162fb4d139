#!/bin/bash
# `vild report` on the fixture runs in tests/data/report_runs (2 VILD and 2 GAIL Pendulum runs): the HTML page has
# Table 3, both learning-curve sections, Figure 11 and every run's config; `--format svg` writes the three figures
# as standalone SVG files that parse as XML; bad input fails with a message. Then the page is opened in headless
# chromium (report_browser_test.py, under Debian's /usr/bin/python3 for python3-websocket): the figures render, no console errors, a screenshot in ARTIFACTS.
set -euo pipefail
vild="$1"
artifacts="$2"
src="$(cd "$(dirname "$0")/../.." && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$src"  # the runs name their dataset relative to the source tree
mkdir -p "$artifacts"

"$vild" report tests/data/report_runs --out "$tmp/report.html" | tee "$tmp/out.txt"
grep -q "wrote $tmp/report.html (4 runs)" "$tmp/out.txt" || { echo "FAIL: expected 4 runs"; exit 1; }
page="$tmp/report.html"
for want in 'id="table3"' 'id="curves_steps_Pendulum-v0_gaussian"' 'id="curves_wall_Pendulum-v0_gaussian"' \
            'id="noise_Pendulum-v0_gaussian"' 'VILD (IS) (2)' 'GAIL (2)' 'Spearman(c_k, noise)' 'k (σ_k)' \
            'vild commit' 'tests/data/report_runs/gail_s2</summary>'; do
  grep -qF "$want" "$page" || { echo "FAIL: the page lacks '$want'"; exit 1; }
done
if grep -qiE '<script|https?://[^"]*\.(js|css|woff)|@import|<link ' "$page"; then
  echo "FAIL: the page loads scripts, styles or fonts"; exit 1
fi
# Figure 11's noise model only for VILD: GAIL has none.
python3 - "$page" <<'PY'
import re, sys
page = open(sys.argv[1]).read()
fig = re.search(r'<figure id="noise_Pendulum-v0_gaussian">(.*?)</figure>', page, re.S).group(1)
labels = re.findall(r'class="series" data-label="([^"]*)" data-points="(\d+)"', fig)
assert labels == [("VILD (IS) (2)", "10")], labels   # 10 demonstrators, one series
PY
cp "$page" "$artifacts/report.html"

"$vild" report tests/data/report_runs --format svg --out "$tmp/svg" > "$tmp/svg.txt"
test "$(ls "$tmp/svg" | wc -l)" -eq 3 || { ls "$tmp/svg"; echo "FAIL: expected 3 SVG files"; exit 1; }
python3 - "$tmp/svg" <<'PY'
import os, sys, xml.etree.ElementTree as ET
d = sys.argv[1]
for f in sorted(os.listdir(d)):
    root = ET.parse(os.path.join(d, f)).getroot()
    assert root.tag == "{http://www.w3.org/2000/svg}svg", (f, root.tag)
    n = int(root.get("data-points"))
    assert n >= 10, (f, n)
    print(f, "points", n)
PY

# Bad input: a message naming the problem, exit status 1, no file.
if "$vild" report "$tmp/nothing_here" --out "$tmp/bad.html" 2> "$tmp/err.txt"; then echo "FAIL: expected an error"; exit 1; fi
cat "$tmp/err.txt"
test ! -e "$tmp/bad.html"

/usr/bin/python3 "$src/tests/cli/report_browser_test.py" "$page" "$artifacts/report.png" 3
echo "PASS"
