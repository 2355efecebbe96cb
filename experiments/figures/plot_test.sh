#!/usr/bin/env bash
# Optional test of plot.py: a tiny sweep (stwp-experiment, $STWP_EXPERIMENT), then every
# figure from its output. Skips (exit 77) when no python3 with matplotlib is found:
# $STWP_PYTHON, python3 on the PATH, /usr/bin/python3 (Debian's python3-matplotlib).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
python=""
for p in "${STWP_PYTHON:-}" python3 /usr/bin/python3; do
  if [ -n "$p" ] && command -v "$p" > /dev/null 2>&1 && "$p" -c "import matplotlib" 2> /dev/null; then
    python=$p
    break
  fi
done
if [ -z "$python" ]; then
  echo "SKIP: no python3 with matplotlib (apt-get install python3-matplotlib); plot.py is optional"
  exit 77
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$STWP_EXPERIMENT" --generators goal-only,sh-wp --local straight --obstacles 2 --speeds 0.5,1.0 \
  --episodes 2 --time-limit 20 --traces 1 --out "$out/run" > /dev/null
"$python" "$here/plot.py" "$out/run" --out "$out/plots" --format png,pdf
for f in fig5.png fig5.pdf paired.png paired.pdf; do
  test -s "$out/plots/$f" || { echo "FAIL: $f not written"; exit 1; }
done
n=$(ls "$out/plots"/overlay_*.png | wc -l)
[ "$n" -eq 2 ] || { echo "FAIL: $n overlays, expected 2 (one per cell)"; exit 1; }
head -c 4 "$out/plots/fig5.png" | grep -q PNG || { echo "FAIL: fig5.png is no PNG"; exit 1; }
echo "plot.py wrote fig5, paired and $n overlays with $python"
