#!/usr/bin/env bash
# luz's accelerators against Embree 3 on ../shared/bench's mesh and ray files, in one run.
# Usage: bench/accel_compare.sh [REPS]   (needs python3, g++, libembree-dev; cargo build --release)
# ACCELS="bvh" limits the luz accelerators run. Prints one JSON line per run and a summary table with luz/Embree ratios.
set -euo pipefail
cd "$(dirname "$0")/.."
REPS=${1:-3}
SHARED=${SHARED:-../shared}
DATA=${DATA:-/tmp/bench-data}
EMB=${EMB:-/tmp/embree_files_bench}
LUZ=${LUZ:-target/release/luz}
[ -f "$DATA/SHA256SUMS" ] || python3 "$SHARED/bench/gen_bench_data.py" "$DATA" >&2
[ -x "$EMB" ] || g++ -O3 -march=native -std=c++17 -pthread "$SHARED/bench/embree_files_bench.cpp" -o "$EMB" -lembree3
[ -x "$LUZ" ] || cargo build --release
OUT=$(mktemp)
for mesh in sphere soup; do
  for rays in primary random; do
    for t in 1 2; do
      "$EMB" --quality medium --threads $t --reps "$REPS" "$DATA/$mesh.obj" "$DATA/${mesh}_$rays.rays" | sed 's/^{/{"accel":"embree",/' >> "$OUT"
      for a in ${ACCELS:-bvh grid kdtree}; do
        "$LUZ" bench accel --mesh "$DATA/$mesh.obj" --rays "$DATA/${mesh}_$rays.rays" --accel $a --threads $t --reps "$REPS" >> "$OUT"
      done
    done
  done
done
cat "$OUT"
python3 - "$OUT" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
key = lambda r: (r['mesh'].split('/')[-1], r['rays_file'].split('/')[-1].split('_')[-1].split('.')[0], r['threads'])
emb = {key(r): r for r in rows if r['accel'] == 'embree'}
print(f"{'mesh':8} {'rays':8} {'T':>2} {'accel':7} {'build s':>8} {'x emb':>6} {'Mrays/s':>8} {'x emb':>6} {'/cpu-s':>7} {'x emb':>6} {'hits':>8} {'d hits':>6} {'sum_t rel':>10} {'MB':>6}")
for r in rows:
    if r['accel'] == 'embree':
        continue
    e = emb[key(r)]
    print(f"{key(r)[0]:8} {key(r)[1]:8} {r['threads']:>2} {r['accel']:7} {r['build_seconds']:8.3f} {r['build_seconds']/e['build_seconds']:6.2f} "
          f"{r['mrays_per_s']:8.2f} {r['mrays_per_s']/e['mrays_per_s']:6.2f} "
          f"{r['mrays_per_cpu_s']:7.2f} {r['mrays_per_cpu_s']/e['mrays_per_cpu_s']:6.2f} {r['hits']:8} {r['hits']-e['hits']:6} "
          f"{abs(r['sum_t']-e['sum_t'])/e['sum_t']:10.2e} {r['memory_bytes']/1e6:6.1f}")
for k, e in sorted(emb.items()):
    print(f"embree {k}: build {e['build_seconds']:.3f} s, {e['mrays_per_s']:.2f} Mrays/s")
PY
rm -f "$OUT"
