#!/usr/bin/env bash
# animz main job: ./run.sh [STEP...]   (no STEP: all of them, in order)
#   setup   install the Debian packages and data (skipped when already there), see scripts/setup.sh
#   build   Release build into build/
#   import  `animz import` every real clip: assimp's BVH, Castle Game Engine's glTF characters, and ../shared
#   compress  `animz compress` every real clip into build/out/ and print the results; the clips of ../shared/data/acl
#           and acl-cge are set against ACL 2.1's figures (../shared/reference) and checked independently
#           (`animz decompress`, then ../shared/tools/sjson_error.py)
# Idempotent: a rerun reuses the packages and the build.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh

BUILD_DIR=${ANIMZ_BUILD_DIR:-build}
ANIMZ=$BUILD_DIR/tools/animz
SHARED=../shared
STEPS=(setup build import compress render)
OUT_DIR=$BUILD_DIR/out

BVH_DIR=/usr/share/assimp/models/BVH
CGE_DIR=/usr/share/doc/castle-game-engine-doc/examples

# Every real clip file, into the array CLIPS; the Debian ones must exist, ../shared is optional.
collect_clips() {
  CLIPS=(
    "$BVH_DIR/01_01.bvh"
    "$BVH_DIR/01_03.bvh"
    "$BVH_DIR/Boxing_Toes.bvh"
    "$CGE_DIR/animations/play_animation/data/gltf_knight/knight.gltf"
    "$CGE_DIR/fps_game/data/avatar/avatar.gltf"
    "$CGE_DIR/creature_behaviors/data/enemy/soldier1.gltf"
    "$CGE_DIR/animations/expose_transformations_to_animate_children/data/humanoid/humanoid.gltf"
  )
  local f
  for f in "${CLIPS[@]}"; do
    [[ -e "$f" ]] || animz_die "missing clip $f (its Debian package's files are gone: run ./run.sh setup)"
  done
  if [[ -d "$SHARED/data" ]]; then
    shopt -s nullglob
    CLIPS+=("$SHARED"/data/gltf/*.gltf "$SHARED"/data/acl*/*.acl.sjson)
    shopt -u nullglob
  else
    animz_say "no $SHARED/data beside the checkout: importing the Debian packages' clips only"
  fi
}

step_setup() { animz_setup; }

step_build() { animz_build "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release; }

step_import() {
  [[ -x "$ANIMZ" ]] || animz_die "$ANIMZ is not built: run ./run.sh build"
  collect_clips
  animz_say "animz import: ${#CLIPS[@]} files"
  "$ANIMZ" import "${CLIPS[@]}"
}

# check_decoded DIR RAW...: for each ACL raw clip, `animz decompress` DIR/<clip>.animz to an .acl.sjson and
# measure it against the raw clip with the shared independent checker; its one-line verdict goes to
# DIR/<clip>.check ("failed: ..." when decompress fails). Runs $ANIMZ_JOBS at a time.
check_decoded() {
  local dir=$1 raw clip
  shift
  for raw in "$@"; do
    clip=$(basename "$raw" .acl.sjson)
    (
      if "$ANIMZ" decompress "$dir/$clip.animz" -o "$dir/$clip.decoded.acl.sjson" >/dev/null 2>"$dir/$clip.check"; then
        # It exits 1 when the max is above its threshold: the figures are still what the table shows.
        python3 "$SHARED/tools/sjson_error.py" "$raw" "$dir/$clip.decoded.acl.sjson" >"$dir/$clip.check" 2>&1 || true
      else
        sed -i '1s/^/failed: /' "$dir/$clip.check"
      fi
    ) &
    while [[ $(jobs -rp | wc -l) -ge $ANIMZ_JOBS ]]; do wait -n || true; done
  done
  wait || true
}

# print_acl_table CSV DIR REFERENCE: one row per clip of CSV (`animz compress --csv`), beside the independent
# check (DIR/<clip>.check) and ACL 2.1's row for the same clip in REFERENCE; then the totals.
print_acl_table() {
  awk -F, -v dir="$2" '
    function num(x) { return x == "" || x == "NA" ? "-" : x }
    function vs(a, b) { return b > 0 ? sprintf("%+.1f%%", 100 * (a - b) / b) : "-" }
    function row(c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, c12, c13, c14, c15) {
      printf "%-24s %9s %9s %9s %6s %8s %6s | %8s %8s | %9s %6s %8s %8s %6s | %7s\n",
        c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, c12, c13, c14, c15
    }
    function rule() { print "------------------------------------------------------------------------------" \
                            "-------------------------------------------------------------------" }
    FNR == 1 { for (i = 1; i <= NF; ++i) col[FILENAME, $i] = i; next }
    FILENAME == ARGV[1] {  # the reference
      name = $col[FILENAME, "clip"]
      ref_bytes[name] = $col[FILENAME, "acl_bytes"]; ref_err[name] = $col[FILENAME, "acl_max_error_cm"]
      ref_within[name] = $col[FILENAME, "acl_pct_samples_within_0.01cm"]; ref_s[name] = $col[FILENAME, "acl_compress_s"]
      next
    }
    {
      f = FILENAME; name = $col[f, "input"]; sub(/.*\//, "", name); sub(/\.acl\.sjson$/, "", name)
      raw = $col[f, "raw_bytes"]; bytes = $col[f, "bytes"]; lean = bytes - $col[f, "skeleton_bytes"]
      err = $col[f, "max_error_mm"] / 10; s = $col[f, "compress_s"]  # the table is in cm, like the ACL figures
      check_err = "-"; check_within = "-"; line = ""
      if ((getline line < (dir "/" name ".check")) > 0) {
        if (line ~ /^failed/) check_err = "failed"
        if (match(line, /max_cm=[0-9.e+-]+/)) check_err = sprintf("%.5f", substr(line, RSTART + 7, RLENGTH - 7))
        if (match(line, /within_pct=[0-9.]+/)) check_within = sprintf("%.3f", substr(line, RSTART + 11, RLENGTH - 11))
      }
      close(dir "/" name ".check")
      acl = (name in ref_bytes) ? ref_bytes[name] + 0 : 0
      if (!n) {
        row("", "animz:", "", "", "", "", "", "check:", "", "ACL 2.1:", "", "", "", "", "")
        row("clip", "raw bytes", "file", "w/o skel", "ratio", "max cm", "time s", "max cm", "within %",
            "bytes", "ratio", "max cm", "within %", "time s", "vs ACL")
        rule()
      }
      row(name, raw, bytes, lean, sprintf("%.2f", raw / lean), sprintf("%.5f", err), sprintf("%.3f", s),
          check_err, check_within, acl ? acl : "-", acl ? sprintf("%.2f", raw / acl) : "-",
          acl ? num(ref_err[name]) : "-", acl ? num(ref_within[name]) : "-", acl ? num(ref_s[name]) : "-",
          vs(lean, acl))
      n++; t_raw += raw; t_bytes += bytes; t_lean += lean; t_s += s; if (err + 0 > t_err) t_err = err + 0
      if (check_within != "-") {
        checked++; if (check_err + 0 > t_check) t_check = check_err + 0
        if (t_within == "" || check_within + 0 < t_within) t_within = check_within + 0
      }
      if (acl) {
        a_n++; a_raw += raw; a_bytes += acl; a_lean += lean; a_s += ref_s[name]
        if (ref_err[name] + 0 > a_err) a_err = ref_err[name] + 0
        if (a_within == "" || ref_within[name] + 0 < a_within) a_within = ref_within[name] + 0
      }
    }
    END {
      if (!n) exit
      rule()
      row("all " n " (max, min within)", t_raw, t_bytes, t_lean, sprintf("%.2f", t_raw / t_lean), sprintf("%.5f", t_err),
          sprintf("%.3f", t_s), checked ? sprintf("%.5f", t_check) : "-", checked ? sprintf("%.3f", t_within) : "-",
          a_n ? a_bytes : "-", a_n ? sprintf("%.2f", a_raw / a_bytes) : "-", a_n ? sprintf("%.4f", a_err) : "-",
          a_n ? sprintf("%.2f", a_within) : "-", a_n ? sprintf("%.3f", a_s) : "-", a_n == n ? vs(t_lean, a_bytes) : "-")
      if (checked < n) print "(" n - checked " clip(s) without the independent check)"
    }' "$3" "$1"
}

# compress_acl_group NAME TITLE REFERENCE RAW...: compresses one folder of ACL raw clips into $OUT_DIR/NAME,
# checks the decoded clips and prints the table.
compress_acl_group() {
  local name=$1 title=$2 reference=$3
  shift 3
  animz_say "animz compress: $# clips from $title -> $OUT_DIR/$name/"
  # Its own table is in the log; the one printed below has the same figures beside ACL's.
  "$ANIMZ" compress "$@" -o "$OUT_DIR/$name/" --csv "$OUT_DIR/$name.csv" >"$OUT_DIR/$name.log" ||
    { cat "$OUT_DIR/$name.log"; animz_die "animz compress failed on $title"; }
  if command -v python3 >/dev/null; then
    animz_say "independent check: animz decompress + sjson_error.py on each clip"
    check_decoded "$OUT_DIR/$name" "$@"
  else
    animz_say "no python3: skipping the independent check (sjson_error.py)"
  fi
  if [[ ! -f "$reference" ]]; then
    animz_say "no $reference: no ACL figures to compare with"
    reference=/dev/null
  fi
  echo
  echo "$title: bound 0.01 cm (0.1 mm) at each bone's vertex_distance (3 cm), every frame and midpoint"
  print_acl_table "$OUT_DIR/$name.csv" "$OUT_DIR/$name" "$reference"
  echo
}

step_compress() {
  [[ -x "$ANIMZ" ]] || animz_die "$ANIMZ is not built: run ./run.sh build"
  collect_clips
  local -a acl=() cge=() other=()
  local f
  for f in "${CLIPS[@]}"; do
    case $f in
      "$SHARED"/data/acl/*) acl+=("$f") ;;
      "$SHARED"/data/acl-cge/*) cge+=("$f") ;;
      *) other+=("$f") ;;
    esac
  done
  rm -rf "$OUT_DIR"
  mkdir -p "$OUT_DIR"

  animz_say "animz compress: ${#other[@]} BVH and glTF files -> $OUT_DIR/other/"
  echo
  echo "BVH and glTF clips: bound 0.01 cm (0.1 mm) at a 3 cm shell, every frame and midpoint; bytes include the"
  echo "skeleton section; max error is animz's own metric on the decoded file (no ACL figures for these files)"
  "$ANIMZ" compress "${other[@]}" -o "$OUT_DIR/other/" --csv "$OUT_DIR/other.csv"
  echo

  if [[ ${#acl[@]} -gt 0 ]]; then
    compress_acl_group acl "../shared/data/acl" "$SHARED/reference/acl_ozz_reference.csv" "${acl[@]}"
  fi
  if [[ ${#cge[@]} -gt 0 ]]; then
    compress_acl_group acl-cge "../shared/data/acl-cge" "$SHARED/reference/acl_ozz_reference_cge.csv" "${cge[@]}"
  fi
  if [[ ${#acl[@]} -gt 0 || ${#cge[@]} -gt 0 ]]; then
    cat <<'END'
Columns:
  raw bytes  frames x joints x 40 (ACL's convention)
  file       the whole .animz file, with its skeleton section (joint names, parents, rest pose), so that
             `animz decompress` and `animz info` work on it alone
  w/o skel   the file minus its skeleton section: exactly what `animz compress --no-skeleton` writes, and
             what ACL's size counts (ACL's compressed clip holds no names or bind pose); ratio and vs ACL
             use this size
  max cm     animz's own metric on the decoded file, every frame and midpoint (CompressStats::max_error)
  check      ../shared/tools/sjson_error.py on `animz decompress` output (.acl.sjson), every frame;
             within % = share of bone-samples within 0.01 cm
  ACL 2.1    ../shared/reference/acl_ozz_reference*.csv (default settings, precision 0.01 cm; measured on
             another run of this kind of machine: compare times as rough ratios only)
END
  fi
}

selected=("$@")
# One frame of the knight's walk, compressed at the default bound, rendered headless through OSMesa with the
# error overlay and the panel: the picture docs/images/knight.png shows.
step_render() {
  local view="$BUILD_DIR/sample_viewer/animz-view" out="$BUILD_DIR/out/render"
  [[ -x "$view" ]] || animz_die "$view is not built: run ./run.sh build"
  rm -rf "$out"
  "$view" "$CGE_DIR/animations/play_animation/data/gltf_knight/knight.gltf" --clip Walk --compress --bones --ui --headless --size 960x600 --frames 10:11 --out "$out"
  animz_say "rendered $out/frame_0010.png ($(stat -c %s "$out/frame_0010.png") bytes) and $out/frames.json"
}

[[ ${#selected[@]} -gt 0 ]] || selected=("${STEPS[@]}")
for step in "${selected[@]}"; do
  declare -F "step_$step" >/dev/null || animz_die "unknown step '$step' (steps: ${STEPS[*]})"
done
for step in "${selected[@]}"; do
  printf '\n=== run.sh: %s ===\n' "$step"
  animz_timed "$step" "step_$step"
done
echo
animz_print_times
