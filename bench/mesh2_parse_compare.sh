#!/usr/bin/env bash
# Parse time of a 1M-triangle mesh2 (../shared/bench's sphere.obj written as POV-Ray mesh2),
# luz against POV-Ray 3.7, same file, same run. Usage: bench/mesh2_parse_compare.sh
set -euo pipefail
cd "$(dirname "$0")/.."
SHARED=${SHARED:-../shared}
DATA=${DATA:-/tmp/bench-data}
LUZ=${LUZ:-target/release/luz}
[ -f "$DATA/sphere.obj" ] || python3 "$SHARED/bench/gen_bench_data.py" "$DATA" >&2
POV="$DATA/sphere_mesh2.pov"
[ -f "$POV" ] || python3 - "$DATA/sphere.obj" "$POV" <<'PY'
import sys
V, F = [], []
for l in open(sys.argv[1]):
    if l.startswith('v '): V.append(l[2:].split())
    elif l.startswith('f '): F.append([int(x) - 1 for x in l[2:].split()])
with open(sys.argv[2], 'w') as f:
    f.write('#version 3.7;\nglobal_settings { assumed_gamma 1 }\ncamera { location <0,0,-3.5> look_at 0 angle 45 }\n')
    f.write('light_source { <2,4,-5> rgb 1 }\nmesh2 {\n vertex_vectors { %d,\n' % len(V))
    f.write(',\n'.join('<%s,%s,%s>' % tuple(v) for v in V))
    f.write('\n }\n face_indices { %d,\n' % len(F))
    f.write(',\n'.join('<%d,%d,%d>' % tuple(t) for t in F))
    f.write('\n }\n pigment { rgb <1,0.8,0.6> }\n}\n')
PY
best_l=999; best_p=999
for rep in 1 2 3; do
  l=$("$LUZ" render "$POV" --width 32 --height 24 --output /tmp/mesh2_luz.png 2>&1 | sed -n 's/.*parse \([0-9.]*\)s.*/\1/p')
  p=$(povray "+I$POV" +O/tmp/mesh2_pov.png +W32 +H24 -D 2>&1 | sed -n 's/.*Parse Time:.*(\([0-9.]*\) seconds).*/\1/p')
  best_l=$(echo "if ($l < $best_l) $l else $best_l" | bc -l); best_p=$(echo "if ($p < $best_p) $p else $best_p" | bc -l)
done
printf 'mesh2 1M triangles: luz parse %.3f s, POV-Ray parse %.3f s, ratio %.3f\n' "$best_l" "$best_p" "$(echo "$best_l / $best_p" | bc -l)"
