#!/usr/bin/env bash
# luz against POV-Ray 3.7 on the same scenes, same switches, same machine, same run.
# Usage: bench/povray_compare.sh [WIDTH HEIGHT [SCENE...]]   (default 1280 960 whitted letters)
# Needs `povray` (Debian package) and a release build of luz (cargo build --release).
set -euo pipefail
cd "$(dirname "$0")/.."
W=${1:-1280}; H=${2:-960}; shift 2 2>/dev/null || true
SCENES=("$@"); [ ${#SCENES[@]} -gt 0 ] || SCENES=(whitted letters)
SHARED=${SHARED:-../shared}
LUZ=${LUZ:-target/release/luz}
OUT=$(mktemp -d)
command -v povray >/dev/null || { echo "povray is not installed (apt-get install povray povray-includes)"; exit 1; }
[ -x "$LUZ" ] || cargo build --release
printf '%-10s %6s %10s %10s %10s %10s %8s %8s\n' scene threads luz_total luz_parse pov_total pov_parse ratio render_ratio
for s in "${SCENES[@]}"; do
  for t in 2; do
    scene="$SHARED/scenes/$s.pov"
    # best of REPS (default 3) for each, luz and POV-Ray interleaved
    best_l=999; best_lp=0; best_p=999; best_pp=0
    for rep in $(seq 1 "${REPS:-3}"); do
      st=$(date +%s.%N)
      lerr=$("$LUZ" render "$scene" --width "$W" --height "$H" --antialias 0.3 --threads "$t" --output "$OUT/$s.luz.png" 2>&1 >/dev/null)
      en=$(date +%s.%N)
      l=$(echo "$en - $st" | bc -l)
      lp=$(echo "$lerr" | sed -n 's/.*parse \([0-9.]*\)s.*/\1/p' | head -1)
      st=$(date +%s.%N)
      perr=$( (cd "$SHARED/scenes" && povray "+I$s.pov" "+O$OUT/$s.pov.png" "+W$W" "+H$H" +A0.3 "+WT$t" -D -V) 2>&1 || true)
      en=$(date +%s.%N)
      p=$(echo "$en - $st" | bc -l)
      pp=$(echo "$perr" | sed -n 's/.*Parse Time:.*(\([0-9.]*\) seconds).*/\1/p' | head -1)
      if (( $(echo "$l < $best_l" | bc -l) )); then best_l=$l; best_lp=${lp:-0}; fi
      if (( $(echo "$p < $best_p" | bc -l) )); then best_p=$p; best_pp=${pp:-0}; fi
    done
    ratio=$(echo "$best_l / $best_p" | bc -l)
    rr=$(echo "($best_l - $best_lp) / ($best_p - $best_pp)" | bc -l)
    printf '%-10s %6s %10.3f %10.3f %10.3f %10.3f %8.3f %8.3f\n' "$s" "$t" "$best_l" "$best_lp" "$best_p" "$best_pp" "$ratio" "$rr"
  done
done
rm -rf "$OUT"
