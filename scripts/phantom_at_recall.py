#!/usr/bin/env python3
"""Phantom rate at a given recall (docs/detection.md §8): compares maps along their precision-recall
frontier instead of at one occupancy threshold, so that a change which only slides along the
frontier (more occupied voxels: more recall and more phantoms) is not mistaken for an improvement.

    python3 scripts/phantom_at_recall.py RECALL EVAL.json [EVAL.json ...]

EVAL.json: `sonarmap evaluate --json`. Its threshold sweep (pr_curve.points, P = 0.55 ... 0.99) gives
(recall, phantom rate) pairs; the phantom rate at RECALL is interpolated linearly between the two
sweep points around it, with the threshold P at which it is reached. Prints n/a when the sweep does
not span RECALL. Also prints the headline figures at the map's own threshold.
"""
import json
import sys


def at_recall(points, target):
    pts = sorted((p["recall"], p["phantom_rate"], p["threshold"]) for p in points
                 if p.get("recall") is not None and p.get("phantom_rate") is not None)
    for (r0, p0, t0), (r1, p1, t1) in zip(pts, pts[1:]):
        if r0 <= target <= r1 and r1 > r0:
            a = (target - r0) / (r1 - r0)
            return p0 + a * (p1 - p0), t0 + a * (t1 - t0)
    return None


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    target = float(sys.argv[1])
    for path in sys.argv[2:]:
        with open(path) as f:
            j = json.load(f)
        h = j["headline"]
        v = at_recall(j["pr_curve"]["points"], target)
        s = f"{100 * v[0]:.2f} % at P = {v[1]:.3f}" if v else "n/a (the sweep does not reach it)"
        print(f"{path}: phantom rate at recall {target}: {s}; at the map's threshold: phantom "
              f"{100 * h['phantom_rate']:.1f} %, recall {h['recall']:.3f}, false objects {h['false_objects']}")


if __name__ == "__main__":
    main()
