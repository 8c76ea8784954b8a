#!/usr/bin/env bash
# Render scenes with two luz binaries and report whether the images are the same bytes.
# Usage: bench/same_bytes.sh OLD_LUZ NEW_LUZ [W H] -- SCENE.pov...   (extra luz flags in LUZ_FLAGS)
set -u
old=$1; new=$2; shift 2
w=320; h=240
if [ "${1:-}" != "--" ]; then w=$1; h=$2; shift 2; fi
shift
tmp=$(mktemp -d)
same=0; differ=0; failed=0
for s in "$@"; do
  name=$(echo "$s" | tr '/' '_')
  "$old" render "$s" --width "$w" --height "$h" --output "$tmp/old_$name.png" --quiet ${LUZ_FLAGS:-} >/dev/null 2>&1
  a=$?
  "$new" render "$s" --width "$w" --height "$h" --output "$tmp/new_$name.png" --quiet ${LUZ_FLAGS:-} >/dev/null 2>&1
  b=$?
  if [ $a -ne 0 ] || [ $b -ne 0 ]; then
    [ $a -ne $b ] && { echo "exit codes differ ($a, $b): $s"; differ=$((differ+1)); continue; }
    failed=$((failed+1)); continue
  fi
  if cmp -s "$tmp/old_$name.png" "$tmp/new_$name.png"; then same=$((same+1)); else echo "DIFFERENT: $s"; differ=$((differ+1)); fi
done
echo "same bytes: $same, different: $differ, not rendered by either: $failed"
rm -rf "$tmp"
[ $differ -eq 0 ]
