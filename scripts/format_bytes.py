#!/usr/bin/env python3
"""Bytes of the .animz format on the measured sets, against ACL 2.1's figures (issue 11).

Compresses every clip of each set with `animz compress IN -o DIR --no-skeleton -j 1` (skeleton sections left
out, as ACL stores none), then prints per clip its bytes, ACL's `acl_bytes` (../shared/reference) and the
ratio, and per set the totals and where the bytes go (header, records, kinds, constants, clip ranges, block
index, and inside the blocks: rate indices, range records, samples). Sets:

  acl      ../shared/data/acl/*.acl.sjson (7 long clips; ACL: acl_ozz_reference.csv)
  cge      ../shared/data/acl-cge/*.acl.sjson (15 short clips; ACL: acl_ozz_reference_cge.csv)
  holdout  short clips kept aside, with no ACL figure: the Castle Game Engine example glTFs at their own
           rates (24-25 Hz; acl-cge holds them at 30 Hz) and the two node-animation glTFs, plus short windows
           of the CMU / Boxing_Toes BVHs cut by this script (every 4th frame, 30 Hz; 12, 24 and 48 frames at
           three offsets) into a temporary folder
  cmu      the three whole BVHs of /usr/share/assimp/models/BVH/ (no ACL figure here: their sjson
           conversions are in the acl set)

--check-error also decompresses each sjson clip (`animz decompress X.animz --skeleton RAW.acl.sjson`) and runs
../shared/tools/sjson_error.py on it; every clip must be within 0.01 cm. Extra compress options go after `--`
(e.g. `-- --block-frames 32`). Run from the checkout: `python3 scripts/format_bytes.py [--sets acl,cge]`.
"""
import argparse
import csv
import glob
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CGE = "/usr/share/doc/castle-game-engine-doc/examples"
BVH = "/usr/share/assimp/models/BVH"
HOLDOUT_GLTF = [
    CGE + "/fps_game/data/avatar/avatar.gltf",
    CGE + "/fps_game/data/knight_creature/knight.gltf",
    CGE + "/third_person_navigation/data/enemy/soldier1.gltf",
    CGE + "/animations/simultaneous_animations_one_scene/data/world.glb",
    CGE + "/network/asynchronous_download/data/gears.gltf",
    CGE + "/terrain/data/oak_tree/oaktree.gltf",
]


def bvh_windows(out_dir):
    """Short 30 Hz windows of each BVH: every 4th frame (3rd for the 100 Hz one), 12/24/48 frames, 3 offsets."""
    made = []
    for name in ("01_01", "01_03", "Boxing_Toes"):
        path = os.path.join(BVH, name + ".bvh")
        if not os.path.exists(path):
            continue
        lines = open(path).read().splitlines()
        at = next(i for i, l in enumerate(lines) if l.strip().startswith("Frames:"))
        step_s = float(lines[at + 1].split(":")[1])
        motion = [l for l in lines[at + 2:] if l.strip()]
        step = max(1, round((1.0 / 30.0) / step_s))
        sampled = motion[::step]
        for frames in (12, 24, 48):
            for k, start in enumerate((0.2, 0.5, 0.8)):
                first = int(start * (len(sampled) - frames))
                out = os.path.join(out_dir, "%s_w%d_%d.bvh" % (name, frames, k))
                with open(out, "w") as f:
                    f.write("\n".join(lines[:at]) + "\n")
                    f.write("Frames: %d\nFrame Time: %.7f\n" % (frames, step_s * step))
                    f.write("\n".join(sampled[first:first + frames]) + "\n")
                made.append(out)
    return made


def acl_figures(shared):
    ref = {}
    for f in ("acl_ozz_reference.csv", "acl_ozz_reference_cge.csv"):
        p = os.path.join(shared, "reference", f)
        if os.path.exists(p):
            for row in csv.DictReader(open(p)):
                ref[row["clip"]] = int(row["acl_bytes"])
    return ref


def breakdown(animz, path):
    """Section bytes and the split of block bytes into rate indices, range records and samples."""
    info = json.loads(subprocess.run([animz, "info", path, "--json", "-"], check=True, capture_output=True,
                                     text=True).stdout)["files"][0]
    s = dict(info["sections"])
    animated = [t for j in info["joint_tracks"] for t in (j["rotation"], j["translation"], j["scale"])
                if t["kind"] == "animated"]
    rotations = sum(1 for j in info["joint_tracks"] if j["rotation"]["kind"] == "animated")
    a, blocks = len(animated), info["blocks"]
    drop = "drop-largest" in info["flags"]
    rate_bytes = blocks * ((4 * a + (2 * rotations if drop else 0) + 7) // 8) if a else 0
    records = blocks * 6 * a
    if info.get("format_version", 2) >= 3 and "block_parts" in info:
        rate_bytes, records = info["block_parts"]["rates"], info["block_parts"]["range_records"]
    s["rates"] = rate_bytes
    s["range_records"] = records
    s["samples"] = s["blocks"] - rate_bytes - records
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--animz", default=os.path.join(ROOT, "build", "tools", "animz"))
    ap.add_argument("--shared", default=os.path.join(os.path.dirname(ROOT), "shared"))
    ap.add_argument("--sets", default="acl,cge,holdout,cmu")
    ap.add_argument("--check-error", action="store_true", help="decompress sjson clips and run sjson_error.py")
    ap.add_argument("--per-clip", action="store_true", help="print every clip, not only those over ACL")
    ap.add_argument("--csv", help="also write one row per clip to this file")
    ap.add_argument("extra", nargs="*", help="options passed to animz compress (after --)")
    args = ap.parse_args()
    ref = acl_figures(args.shared)
    tmp = tempfile.mkdtemp(prefix="animz_bytes_")
    sets = {
        "acl": sorted(glob.glob(os.path.join(args.shared, "data", "acl", "*.acl.sjson"))),
        "cge": sorted(glob.glob(os.path.join(args.shared, "data", "acl-cge", "*.acl.sjson"))),
        "holdout": [p for p in HOLDOUT_GLTF if os.path.exists(p)] + bvh_windows(tmp),
        "cmu": [os.path.join(BVH, n) for n in ("01_01.bvh", "01_03.bvh", "Boxing_Toes.bvh")
                if os.path.exists(os.path.join(BVH, n))],
    }
    rows = []
    failed = False
    for name in args.sets.split(","):
        out = os.path.join(tmp, name)
        os.makedirs(out, exist_ok=True)
        res = subprocess.run([args.animz, "compress", *sets[name], "-o", out, "--no-skeleton", "-j", "1",
                              "--csv", "-", *args.extra], capture_output=True, text=True)
        if res.returncode != 0:
            sys.exit("animz compress failed on set %s: %s" % (name, res.stderr.strip()))
        total = {"bytes": 0, "acl": 0, "seconds": 0.0, "over": [], "clips": 0}
        parts = {}
        for r in csv.DictReader(res.stdout.splitlines()):
            b, clip = int(r["bytes"]), r["clip"]
            acl = ref.get(clip) if name in ("acl", "cge") else None
            err_cm = None
            if args.check_error and r["input"].endswith(".acl.sjson"):
                dec = r["output"] + ".acl.sjson"
                subprocess.run([args.animz, "decompress", r["output"], "--skeleton", r["input"], "-o", dec],
                               check=True, capture_output=True)
                e = subprocess.run([sys.executable, os.path.join(args.shared, "tools", "sjson_error.py"),
                                    r["input"], dec], capture_output=True, text=True)
                m = re.search(r"max_cm=([0-9.eE+-]+)", e.stdout)
                err_cm = float(m.group(1)) if m else None
                if e.returncode != 0:
                    failed = True
            for k, v in breakdown(args.animz, r["output"]).items():
                parts[k] = parts.get(k, 0) + v
            total["bytes"] += b
            total["clips"] += 1
            total["seconds"] += float(r["compress_s"])
            if acl:
                total["acl"] += acl
                if b > acl:
                    total["over"].append("%s %d vs %d (%.3fx)" % (clip, b, acl, b / acl))
            rows.append({"set": name, "clip": clip, "frames": r["frames"], "bytes": b, "acl_bytes": acl or "",
                         "ratio": "%.4f" % (b / acl) if acl else "", "max_error_mm": r["max_error_mm"],
                         "sjson_error_cm": err_cm if err_cm is not None else "", "compress_s": r["compress_s"]})
            if args.per_clip:
                print("  %-8s %-34s %8d %8s %7s %s" % (name, clip, b, acl or "-", "%.3f" % (b / acl) if acl else "-",
                                                     "err %.4f cm" % err_cm if err_cm is not None else ""))
        ratio = " = %.3fx ACL (%d)" % (total["bytes"] / total["acl"], total["acl"]) if total["acl"] else ""
        print("%-8s %3d clips %10d bytes%s, compress %.3f s, larger than ACL: %s" % (
            name, total["clips"], total["bytes"], ratio, total["seconds"],
            "; ".join(total["over"]) if total["over"] else "none"))
        print("         " + ", ".join("%s %d" % (k, parts[k]) for k in (
            "header", "records", "track_kinds", "constants", "clip_ranges", "block_index", "rates",
            "range_records", "samples") if k in parts))
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
    if failed:
        sys.exit("some clip is over 0.01 cm (sjson_error.py)")


if __name__ == "__main__":
    main()
