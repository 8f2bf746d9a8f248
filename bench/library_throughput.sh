#!/usr/bin/env bash
# Library throughput (issue 13 item 1): every real clip this machine has, in one `animz compress` command, at -j 1
# and at -j N (default: every core), the outputs compared byte for byte; then `animz verify` on every file made
# from a multi-clip glTF, checking that it finds the clip the file was made from. Asserts nothing about time;
# prints the figures docs/cli.md quotes. Not part of ctest (it takes a minute and measures wall time).
#
#   bench/library_throughput.sh [ANIMZ] [WORK_DIR]      (defaults: build/tools/animz, a fresh temporary folder)
#   ANIMZ_BENCH_RUNS=3 ANIMZ_BENCH_JOBS=2 bench/library_throughput.sh
#
# The inputs: ../shared/data (when present), the Castle Game Engine examples' glTFs and the CMU BVHs (Debian
# packages castle-game-engine-doc and assimp-testmodels). Needs python3 to read animz's --json output.
set -euo pipefail
cd "$(dirname "$0")/.."
animz=$(realpath "${1:-build/tools/animz}")
work=${2:-$(mktemp -d /tmp/animz_library_throughput.XXXXXX)}
runs=${ANIMZ_BENCH_RUNS:-3}
jobs=${ANIMZ_BENCH_JOBS:-$(nproc)}
inputs=()
[[ -d ../shared/data ]] && inputs+=(../shared/data)
inputs+=(/usr/share/doc/castle-game-engine-doc/examples /usr/share/assimp/models/BVH)
mkdir -p "$work"

echo "animz library throughput: $("$animz" --version), $(nproc) core(s), $runs run(s) per -j"
echo "inputs: ${inputs[*]}"
echo "load before: $(uptime)"

# summary J RUN: one line of the run's --json summary (files that hold no clip, such as static scenes, are the
# failures; their messages are in WORK_DIR/errors_J_RUN.txt).
summary() {
  python3 - "$work/j$1_$2.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))["summary"]
print(f'{s["files"]} files, {s["clips"]} clips ({s["failed"]} failed), {s["raw_bytes"]/1e6:.2f} MB raw -> '
      f'{s["bytes"]/1e6:.3f} MB, max error {s["max_error_mm"]:.4f} mm | wall {s["wall_s"]:.2f} s, '
      f'{s["raw_mb_per_s"]:.2f} raw MB/s, {s["clips_per_s"]:.1f} clips/s')
EOF
}

for j in 1 "$jobs"; do
  for r in $(seq 1 "$runs"); do
    rm -rf "$work/lib_j$j"
    # Exit 1 means some file failed (reported in the JSON's failures); the figures still stand.
    /usr/bin/time -f "%e %U %S" -o "$work/time_j${j}_$r" "$animz" compress "${inputs[@]}" -o "$work/lib_j$j" \
      -j "$j" --quiet --json "$work/j${j}_$r.json" 2>"$work/errors_j${j}_$r.txt" || true
    # time(1) puts "Command exited with non-zero status 1" before its figures then.
    read -r wall user sys < <(tail -n 1 "$work/time_j${j}_$r")
    printf -- '-j %s run %s: %s | process: wall %s s, user %s s, sys %s s\n' "$j" "$r" "$(summary "$j" "$r")" \
      "$wall" "$user" "$sys"
  done
done

if diff -r "$work/lib_j1" "$work/lib_j$jobs" >/dev/null; then
  echo "outputs of -j 1 and -j $jobs: byte-identical ($(find "$work/lib_j1" -type f | wc -l) files)"
else
  echo "outputs of -j 1 and -j $jobs: DIFFER"
  exit 1
fi

# verify on every file made from a glTF with several clips: it must name the clip the file was made from.
python3 - "$work/j1_1.json" >"$work/multi.txt" <<'EOF'
import json, sys, collections
by_input = collections.defaultdict(list)
for c in json.load(open(sys.argv[1]))["clips"]:
    if c.get("ok") and c["input"].lower().endswith((".gltf", ".glb")):
        by_input[c["input"]].append((c["clip"], c["output"]))
for source, clips in sorted(by_input.items()):
    if len(clips) > 1:
        print("\t".join([source] + [f"{clip}\t{out}" for clip, out in clips]))
EOF
checked=0 wrong=0 sources=0
while IFS=$'\t' read -r -a row; do
  source=${row[0]}
  files=() expected=()
  for ((i = 1; i < ${#row[@]}; i += 2)); do expected+=("${row[i]}"); files+=("${row[i + 1]}"); done
  sources=$((sources + 1))
  "$animz" verify "$source" "${files[@]}" --json "$work/verify.json" >/dev/null 2>"$work/verify.err" || true
  found=$(python3 -c 'import json,sys; print("\n".join(f.get("clip", "?") for f in json.load(open(sys.argv[1]))["files"]))' \
    "$work/verify.json")
  i=0
  while read -r clip; do
    checked=$((checked + 1))
    if [[ "$clip" != "${expected[i]}" ]]; then
      wrong=$((wrong + 1))
      echo "verify $source ${files[i]}: took clip '$clip', the file was made from '${expected[i]}'"
    fi
    i=$((i + 1))
  done <<<"$found"
done <"$work/multi.txt"
echo "verify: $checked files from $sources multi-clip glTF(s), $wrong took the wrong clip"
echo "load after: $(uptime)"
echo "work folder: $work"
[[ $wrong -eq 0 ]]
