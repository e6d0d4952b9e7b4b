#!/usr/bin/env bash
# drape's pictures beside Blender's Cycles from the same cached frames: the sphere drape,
# the A-line skirt, the sleeveless top and Cusick drapes of silk and denim (the drape
# tester's scene with each preset). For each: simulate, `drape still --save-draw-list`
# (drape's picture and what it drew), Cycles on that draw list
# (tests/bench/blender_reference.py), and a strip drape | Cycles | difference. Prints the
# render time of each. Needs the build and Debian's `blender` (not a dependency of drape).
#
#   bash tests/bench/blender_reference.sh [SAMPLES] [WxH]   # from the repository root; default 64, 1280x720
set -euo pipefail
samples=${1:-64}
size=${2:-1280x720}
out=output/blender_reference
drape=./build/drape
command -v blender > /dev/null || { echo "blender_reference: Blender is not installed (apt-get install blender)" >&2; exit 2; }
mkdir -p "$out/scenes"
rm -rf "$out/scenes/fabrics" && cp -r scenes/fabrics "$out/scenes/fabrics"  # presets are found beside the scenes
for s in drape_sphere skirt_a_line top_sleeveless; do
  rm -rf "$out/scenes/$s" && cp -r "scenes/$s" "$out/scenes/$s"
done
for f in silk denim; do
  rm -rf "$out/scenes/cusick_$f" && cp -r scenes/drape_tester "$out/scenes/cusick_$f"
  sed -i "s/^preset = .*/preset = \"$f\"/" "$out/scenes/cusick_$f/scene.toml"
done
printf '| scene (%s) | drape still (s) | Cycles, %s samples (s) |\n|---|---|---|\n' "$size" "$samples" > "$out/times.md"
for s in drape_sphere skirt_a_line top_sleeveless cusick_silk cusick_denim; do
  dir="$out/$s"
  "$drape" simulate "$out/scenes/$s/scene.toml" --output "$dir" -q
  t0=$(date +%s.%N)
  "$drape" still "$out/scenes/$s/scene.toml" --output "$dir" -o "$dir/drape.png" --size "$size" --save-draw-list "$dir/draw_list"
  t1=$(date +%s.%N)
  cycles=$(blender -b --factory-startup -P tests/bench/blender_reference.py -- "$dir/draw_list" "$dir/cycles.png" "$samples" 2>&1 |
           sed -n 's/.*rendered in \([0-9.]*\) s.*/\1/p')
  "$drape" compare "$dir/cycles.png" "$dir/drape.png" --strip "$dir/side_by_side.png" > /dev/null || true
  printf '| %s | %.2f | %s |\n' "$s" "$(echo "$t1 - $t0" | bc)" "${cycles:-failed}" | tee -a "$out/times.md"
done
echo "blender_reference: pictures in $out/*/side_by_side.png (drape | Cycles | difference), times in $out/times.md"
