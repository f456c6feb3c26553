#!/usr/bin/env python3
"""Splits a `perf record --call-graph dwarf` profile of `sonarmap map` into its stages.

  taskset -c 0 perf record -F 1000 --call-graph dwarf,16384 -o P sonarmap map L -o M -q --no-voxels-csv
  perf script -i P | python3 bench/map_stages.py [CPU_MS_PER_FRAME]

Each sample goes to the first stage below whose function appears anywhere in its call chain (so a
checksum inside the map save counts as the checksum); samples in LZ4 / Blosc, whose frames lose
their call chain, count as the OpenVDB write. With CPU ms per frame (e.g. /usr/bin/time's user +
sys over the frames) the shares are also printed as ms per frame. docs/performance.md §9.
"""
import collections
import sys

STAGES = [
    ("write: the two checksums", ["mapChecksum", "stampFileChecksumAs", "XXH3_64bits_update", "XXH3_hashLong"]),
    ("write: OpenVDB + LZ4", ["writeGrids", "Archive::write"]),
    ("write: grids filled", ["mapToGrids"]),
    ("write: occupied.ply", ["exportPly"]),
    ("write: summary, run.json, track.csv", ["summarizeMap", "writeMappingOutputs"]),
    ("read + decode PNG", ["DatasetSource::readImage", "readGreyPng"]),
    ("tensor build (integrate)", ["buildProbabilityTensor"]),
    ("detection + pooling", ["TensorIntegrator::prepare", "SensorChain::prepare"]),
    ("elevation attribution (integrate)", ["attributeElevationToMap"]),
    ("voxel update, block planning (integrate)", ["TensorIntegrator::apply", "SensorChain::apply"]),
    ("map copied out of the mapper", ["Mapper::snapshot"]),
    ("start-up (dynamic linking)", ["_dl_", "dl_main"]),
]


def main():
    per_frame = float(sys.argv[1]) if len(sys.argv) > 1 else None
    counts = collections.Counter()
    total = 0
    chain = []

    def flush():
        nonlocal total
        if not chain:
            return
        total += 1
        for name, marks in STAGES:
            if any(m in f for f in chain for m in marks):
                counts[name] += 1
                return
        if "liblz4" in chain[0] or "libblosc" in chain[0]:
            counts["write: OpenVDB + LZ4"] += 1
            return
        counts["other"] += 1

    for line in sys.stdin:
        if not line.strip():
            flush()
            chain = []
        elif line.startswith((" ", "\t")):
            parts = line.strip().split(" ", 1)
            chain.append(parts[1] if len(parts) > 1 else parts[0])
    flush()
    for name in [s for s, _ in STAGES] + ["other"]:
        share = 100.0 * counts[name] / max(total, 1)
        ms = f"  {share * per_frame / 100.0:5.1f} ms" if per_frame else ""
        print(f"{share:5.1f} %{ms}  {name}")
    print(f"{total} samples")


if __name__ == "__main__":
    main()
