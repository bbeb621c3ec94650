#!/usr/bin/env bash
# run's HTML report in a real browser (headless Chromium): every picture loads, both drawings
# (map, timeline) render with their screen-reader title, every picture has a caption and alt
# text, and the page stays short. Exits 77 (skipped) when no Chromium is installed.
set -euo pipefail
wf=$1
work=$2
scenario=${3:-walk_t_junction}
browser=""
for b in chromium-headless-shell chromium chromium-browser google-chrome; do
  if command -v "$b" > /dev/null 2>&1; then
    browser=$b
    break
  fi
done
if [ -z "$browser" ]; then
  echo "SKIPPED: no headless Chromium (apt-get install chromium-headless-shell, or chromium)"
  exit 77
fi
rm -rf "$work"
mkdir -p "$work"
"$wf" run "$scenario" --out "$work/run" > "$work/run.log"
# A copy of the page with a probe that reports what the browser made of it once loaded.
probe='<script>
window.addEventListener("load", () => {
  const imgs = [...document.images];
  const broken = imgs.filter(i => !i.complete || i.naturalWidth === 0).map(i => i.getAttribute("src"));
  const noalt = imgs.filter(i => !(i.getAttribute("alt") || "").trim()).length;
  const figs = [...document.querySelectorAll("figure")];
  const nocap = figs.filter(f => !f.querySelector("figcaption") || !f.querySelector("figcaption").textContent.trim()).length;
  const svgs = [...document.querySelectorAll("body svg")];
  const drawn = svgs.filter(s => { const r = s.getBoundingClientRect(); return [r.width > 100, r.height > 50, !!s.querySelector("title"), !!s.querySelector("desc")].every(Boolean); }).length;
  const p = document.createElement("pre");
  p.id = "wayfind-probe";
  p.textContent = "PROBE images=" + imgs.length + " broken=" + broken.length + " noalt=" + noalt +
      " figures=" + figs.length + " nocaption=" + nocap + " svgs=" + svgs.length + " drawn=" + drawn +
      " height=" + document.documentElement.scrollHeight + " first_broken=" + (broken[0] || "-");
  document.body.appendChild(p);
});
</script>'
html=$(cat "$work/run/index.html")
printf '%s' "${html%</body>*}$probe</body>${html##*</body>}" > "$work/run/probe.html"
grep -q "wayfind-probe" "$work/run/probe.html" || { echo "the page has no </body>" >&2; exit 1; }
"$browser" --headless --no-sandbox --disable-gpu --allow-file-access-from-files \
  --virtual-time-budget=20000 --dump-dom "file://$work/run/probe.html" \
  > "$work/dom.html" 2> "$work/browser.log" || { cat "$work/browser.log" >&2; exit 1; }
line=$(grep -o "PROBE images=[0-9][^<]*" "$work/dom.html" || true)
[ -n "$line" ] || { echo "the browser ran no probe:" >&2; tail -5 "$work/browser.log" >&2; exit 1; }
echo "$browser: $line"
val() { echo "$line" | sed -nE "s/.* $1=([^ ]+).*/\1/p"; }
[ "$(val images)" -ge 5 ] || { echo "too few pictures" >&2; exit 1; }
[ "$(val broken)" = 0 ] || { echo "broken pictures, e.g. $(val first_broken)" >&2; exit 1; }
[ "$(val noalt)" = 0 ] || { echo "pictures without alt text" >&2; exit 1; }
[ "$(val nocaption)" = 0 ] || { echo "figures without a caption" >&2; exit 1; }
[ "$(val svgs)" -ge 2 ] && [ "$(val drawn)" = "$(val svgs)" ] ||
  { echo "a drawing did not render or has no title and description" >&2; exit 1; }
[ "$(val height)" -lt 20000 ] || { echo "the page is $(val height) px tall" >&2; exit 1; }
rm -rf "$work"
echo "report in the browser ok"
