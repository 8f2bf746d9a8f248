#!/usr/bin/env python3
"""animz's playback and seek times against ACL 2.1's from the side-by-side CSV (issue 11's time targets).

Reads the output of `animz_bench_runtime` (its "### Summary" table and each clip's "N animated sub-tracks"
line) from the files given, joins each clip with the ACL rows of
../shared/reference/side_by_side_2026-12-17.csv, and prints per set the ratio of sums ACL / animz (sum of
ACL's ns per pose over the set's clips, over the sum of animz's), once per ACL build (`acl_flags` sse41 and
avx2), for forward (every frame), seek (random times) and the 60 Hz display times, beside the same ratio between
that CSV's own animz and ACL rows. Sets: the long clips (no `cge_` prefix), the CGE clips, those of them with
something animated, and the clips with nothing animated.

This is an estimate, not a side-by-side run: ACL's figures are the CSV's (measured 2026-12-17 on the same
machine kind), animz's are this machine's now. Medians both (the bench's median figure; the CSV's
`*_ns_median`). Clips without a CSV row (e.g. `--frames` cuts) are listed and left out.

Run from the checkout:
  taskset -c 1 build/bench/animz_bench_runtime ../shared/data/acl/*.sjson --only forward,forward60,seek \
      --budget-ms 100 --repeat 3 > /tmp/long.txt   # the same over ../shared/data/acl-cge > /tmp/cge.txt
  python3 scripts/forward_vs_acl.py /tmp/long.txt /tmp/cge.txt [--csv PATH]
"""
import argparse
import csv
import os
import re
import sys

# (bench summary column, CSV column) per measure.
MEASURES = [("forward", "forward", "forward_ns_median"),
            ("seek", "seek", "seek_ns_median"),
            ("60 Hz", "fwd 60 Hz", "display60_ns_median")]


def read_bench(path):
    """{clip: {column: value}} from the Summary table, with 'animated' from each clip's heading line."""
    clips, animated, header, label = {}, {}, None, None
    with open(path) as f:
        for line in f:
            m = re.match(r"### (\S+)$", line.strip())
            if m:
                label = m.group(1)
                continue
            m = re.search(r"(\d+) animated sub-tracks", line)
            if m and label:
                animated[label] = int(m.group(1))
            if not line.startswith("|"):
                header = None if not line.strip() else header
                continue
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if cells[0] == "clip" and "forward" in cells:
                header = cells
            elif header and not cells[0].startswith("---") and len(cells) == len(header):
                clips[cells[0]] = dict(zip(header, cells))
    for name, row in clips.items():
        row["animated"] = animated.get(name)
    return clips


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default_csv = os.path.join(here, "..", "..", "shared", "reference", "side_by_side_2026-12-17.csv")
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("outputs", nargs="+", help="animz_bench_runtime output files")
    ap.add_argument("--csv", default=default_csv, help="the side-by-side CSV (default ../shared/reference/...)")
    args = ap.parse_args()

    bench = {}
    for path in args.outputs:
        bench.update(read_bench(path))
    if not bench:
        sys.exit("forward_vs_acl.py: no Summary table in " + ", ".join(args.outputs))
    try:
        with open(args.csv) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"forward_vs_acl.py: {args.csv}: {e.strerror}")
    csv_ns = {}  # (clip, library, flags) -> row
    for row in rows:
        csv_ns[(row["clip"], row["library"], row["acl_flags"])] = row
    flags = sorted({row["acl_flags"] for row in rows}, reverse=True)  # sse41, avx2

    missing = sorted(c for c in bench if (c, "acl", flags[0]) not in csv_ns)
    if missing:
        print("no side-by-side row (left out): " + ", ".join(missing))
    known = [c for c in bench if c not in missing]
    sets = [("long clips", [c for c in known if not c.startswith("cge_")]),
            ("CGE clips", [c for c in known if c.startswith("cge_")]),
            ("CGE clips, something animated", [c for c in known if c.startswith("cge_") and bench[c]["animated"]]),
            ("nothing animated", [c for c in known if bench[c]["animated"] == 0])]

    print("\nACL / animz, ratio of sums of the median ns per pose; ACL " + " / ".join(flags) +
          "; in brackets the same ratio between the CSV's own animz and ACL rows.\n")
    print("| set | clips | " + " | ".join(f"{m[0]}: animz ns (sum)" for m in MEASURES) + " | " +
          " | ".join(f"{m[0]}: ACL / animz" for m in MEASURES) + " |")
    print("|---|---:|" + "---:|" * (2 * len(MEASURES)))
    for name, clips in sets:
        if not clips:
            continue
        sums, ratios = [], []
        for _, column, csv_column in MEASURES:
            ours = [number(bench[c].get(column)) for c in clips]
            if any(v is None for v in ours):
                sums.append("-")
                ratios.append("-")
                continue
            sums.append(f"{sum(ours):.1f}")
            parts = []
            for fl in flags:
                acl = sum(float(csv_ns[(c, "acl", fl)][csv_column]) for c in clips)
                old = sum(float(csv_ns[(c, "animz", fl)][csv_column]) for c in clips)
                parts.append(f"{acl / sum(ours):.2f}x ({acl / old:.2f}x)")
            ratios.append(" / ".join(parts))
        print(f"| {name} | {len(clips)} | " + " | ".join(sums) + " | " + " | ".join(ratios) + " |")
    print("\nper clip, forward: ACL " + " / ".join(flags) + " over animz")
    for c in known:
        ours = number(bench[c].get("forward"))
        if ours:
            parts = [f"{float(csv_ns[(c, 'acl', fl)]['forward_ns_median']) / ours:.2f}x" for fl in flags]
            print(f"  {c}: animz {ours:.1f} ns, " + " / ".join(parts))


if __name__ == "__main__":
    main()
