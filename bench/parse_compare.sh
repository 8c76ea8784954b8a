#!/usr/bin/env bash
# Parse time of luz against POV-Ray 3.7, in one run on the same machine, for the
# scenes the POV-Ray-workflows issue names: a #for loop writing 40,000 array
# elements, and advanced/benchmark/benchmark.pov. Each is parsed REPS times by
# each program (tiny image, so the render is nothing); the best time of each is kept.
#   bash bench/parse_compare.sh [LUZ] [REPS]
set -euo pipefail
cd "$(dirname "$0")/.."
luz=${1:-target/release/luz}
reps=${2:-8}
inc=/usr/share/povray-3.7/include
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/array40k.pov" <<'POV'
#declare N = 40000;
#declare A = array[N];
#for (I, 0, N - 1)
  #declare A[I] = I * 2;
#end
sphere { 0, 1 pigment { rgb 1 } }
light_source { <5, 5, -5> rgb 1 }
camera { location -5*z look_at 0 }
POV
best() { sort -g | head -1; }
run() { # name dir scene
  local name=$1 dir=$2 scene=$3
  local l p
  l=$(cd "$dir" && for _ in $(seq "$reps"); do
        "$OLDPWD/$luz" render "$scene" --width 8 --height 6 --output "$tmp/l.png" --include-path "$inc" 2>&1 |
          sed -n 's/.*parse \([0-9.]*\)s.*/\1/p'
      done | best)
  p=$(cd "$dir" && for _ in $(seq "$reps"); do
        povray +I"$scene" +O"$tmp/p.png" +W8 +H6 -D -V +L"$inc" 2>&1 |
          sed -n 's/.*Parse Time:.*(\([0-9.]*\) seconds).*/\1/p'
      done | best)
  printf '%-14s luz %7.3f s   POV-Ray %7.3f s   ratio %.2f\n' "$name" "$l" "$p" "$(echo "$l / $p" | bc -l)"
}
run array40k "$tmp" array40k.pov
run benchmark /usr/share/povray-3.7/scenes/advanced/benchmark benchmark.pov
