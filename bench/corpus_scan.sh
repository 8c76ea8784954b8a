#!/usr/bin/env bash
# Parse-and-render POV-Ray 3.7's sample scenes (Debian povray-examples) at a tiny size and
# count how many luz accepts. Prints one line per failing scene and a summary.
# Usage: bench/corpus_scan.sh [SCENES_DIR] > scan.txt
set -u
cd "$(dirname "$0")/.."
DIR=${1:-/usr/share/povray-3.7/scenes}
LUZ=$(realpath "${LUZ:-target/release/luz}")
INC=/usr/share/povray-3.7/include
OUT=$(mktemp -d)
ok=0; err=0; panic=0; timeout=0; n=0
while IFS= read -r f; do
  n=$((n+1))
  d=$(dirname "$f"); b=$(basename "$f" .pov)
  msg=$(cd "$d" && timeout 30 "$LUZ" render "$b.pov" --width 32 --height 24 --threads 1 --output "$OUT/$n.png" --quiet --include-path "$INC" 2>&1)
  rc=$?
  if [ $rc = 0 ]; then ok=$((ok+1));
  elif [ $rc = 124 ]; then timeout=$((timeout+1)); echo "TIMEOUT $f";
  elif echo "$msg" | grep -q panicked || [ $rc = 101 ]; then panic=$((panic+1)); echo "PANIC $f: $(echo "$msg" | grep panicked | head -1)";
  else err=$((err+1)); echo "ERROR $f: $(echo "$msg" | grep -m1 'error:' | sed 's/^.*error: //')"; fi
done < <(find -L "$DIR" -name '*.pov' | sort)
echo "scenes $n: ok $ok, parse errors $err, panics $panic, timeouts $timeout"
rm -rf "$OUT"
