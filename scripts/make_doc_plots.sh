#!/usr/bin/env bash
# Makes the pictures of docs/cli.md (docs/images/*.png) with the project's own tools, from the Debian data
# packages' clips (the CGE knight, CMU 01_01):
#   scripts/make_doc_plots.sh [BUILD_DIR]      (default build; needs its animz and animz-plot)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
animz=$build/tools/animz plot=$build/tools/animz-plot
knight=/usr/share/doc/castle-game-engine-doc/examples/animations/play_animation/data/gltf_knight/knight.gltf
cmu=/usr/share/assimp/models/BVH/01_01.bvh
work=$(mktemp -d /tmp/animz_doc_plots.XXXXXX)
trap 'rm -rf "$work"' EXIT

# Size against threshold: each clip compressed at six bounds.
specs=()
i=0
for mm in 0.01 0.03 0.1 0.3 1 3; do
  i=$((i + 1))
  "$animz" compress "$knight" "$cmu" --clip Walk --clip Attack --clip 01_01 -o "$work/t$i" --threshold "$mm" \
    --quiet --json "$work/t$mm.json"
  for clip in Walk Attack 01_01; do specs+=("$clip:$mm=$work/t$mm.json"); done
done
"$plot" sizes docs/images/size_vs_threshold.png "${specs[@]}"

# Error over time of the knight's Walk at the default bound (0.1 mm), every frame and midpoint.
"$animz" compress "$knight" --clip Walk -o "$work/walk.animz" --quiet
"$animz" verify "$knight" "$work/walk.animz" --json "$work/verify.json" --timeline >/dev/null
"$plot" timeline docs/images/error_over_time.png "$work/verify.json" --bound 0.1

# Bits per block of CMU 01_01 (2,751 frames at 120 Hz).
"$animz" compress "$cmu" -o "$work/01_01.animz" --quiet
"$animz" info "$work/01_01.animz" --json "$work/info.json" >/dev/null
"$plot" blocks docs/images/bits_per_block.png "$work/info.json"
echo "wrote docs/images/size_vs_threshold.png, error_over_time.png, bits_per_block.png"
