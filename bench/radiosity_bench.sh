#!/usr/bin/env bash
# Radiosity benchmarks, side by side with POV-Ray where it has the method:
#  1. Mitsuba's Cornell box, >= 10,000 patches, Gauss-Seidel to 1 % residual;
#  2. radiosity_room.pov, >= 20,000 patches to 0.1 % residual, 640 x 480;
#  3. hierarchical radiosity on >= 100,000 patches (the Cornell box cut finer: 341,523),
#     with its link count against n^2;
#  4. POV-Ray's radiosity {} (irradiance cache) on radiosity_room.pov at 640 x 480:
#     luz's classic method against POV-Ray 3.7, same scene and settings, on 1 and 2 threads.
# Usage: bench/radiosity_bench.sh [path/to/luz] (default target/release/luz); needs ../shared.
set -euo pipefail
cd "$(dirname "$0")/.."
LUZ=${1:-target/release/luz}
SHARED=${SHARED:-../shared}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
secs() { /usr/bin/time -f %e "$@" 2>&1 >/dev/null | tail -1; }
line() { grep -E "luz: radiosity:" | sed 's/^luz: //'; }

echo "# 1. Cornell box, Gauss-Seidel to 1 % residual, 2 threads"
"$LUZ" render "$SHARED/scenes/cornell_box.pov" --method radiosity --residual 0.01 --threads 2 \
  --width 256 --height 256 --output "$OUT/c.png" 2>&1 | line
echo "# 2. radiosity_room.pov, --patch-size 0.14, 0.1 % residual, 640 x 480, 2 threads"
s=$(date +%s.%N)
"$LUZ" render "$SHARED/scenes/radiosity_room.pov" --method radiosity --patch-size 0.14 --residual 0.001 \
  --threads 2 --width 640 --height 480 --output "$OUT/r.png" 2>&1 | line
echo "whole render: $(echo "$(date +%s.%N) - $s" | bc) s"
echo "# 3. hierarchical radiosity, Cornell box at --patch-size 0.04, 2 threads"
s=$(date +%s.%N)
"$LUZ" render "$SHARED/scenes/cornell_box.pov" --method radiosity --solver hierarchical --patch-size 0.04 \
  --threads 2 --width 256 --height 256 --output "$OUT/h.png" 2>&1 | line
echo "whole render: $(echo "$(date +%s.%N) - $s" | bc) s"
echo "# 4. irradiance cache, radiosity_room.pov 640 x 480 (PAIRS pairs, default 5: luz then POV-Ray)"
cp "$SHARED/scenes/radiosity_room.pov" "$OUT/"
for t in 1 2; do
  ratios=()
  for i in $(seq "${PAIRS:-5}"); do
    l=$(cd "$OUT" && secs "$OLDPWD/$LUZ" render radiosity_room.pov --width 640 --height 480 --threads $t --output luz.png --quiet)
    if command -v povray >/dev/null; then
      p=$(cd "$OUT" && secs povray +Iradiosity_room.pov +W640 +H480 +WT$t -D -V +Opov.png)
      r=$(echo "scale=3; $l / $p" | bc)
      ratios+=("$r")
      echo "threads $t: luz $l s, POV-Ray $p s, ratio $r"
    else
      echo "threads $t: luz $l s (povray not installed)"
    fi
  done
  if [ ${#ratios[@]} -gt 0 ]; then
    echo "threads $t: median ratio $(printf '%s\n' "${ratios[@]}" | sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')"
  fi
done
