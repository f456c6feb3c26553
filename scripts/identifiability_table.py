#!/usr/bin/env python3
"""Phantoms split by identifiability (docs/detection.md §10), one line per evaluation.

    python3 scripts/identifiability_table.py [--recall R] EVAL.json [EVAL.json ...]

EVAL.json: `sonarmap evaluate --identifiability --json`. Prints, at the map's own threshold, the
phantom rate, recall, the phantoms identifiable by first-return free space / by a silent arc only,
the unidentifiable ones (sharing every arc with a surface / hidden / unseen) and the best phantom
rate a map could reach at that recall if every identifiable phantom were removed
(unidentifiable / (occupied - buried - identifiable)). With --recall R, also the phantom rate and
the identifiable-phantom rate (identifiable / (occupied - buried)) at recall R, interpolated linearly
in the threshold sweep as scripts/phantom_at_recall.py does: a method that removes identifiable
phantoms lowers the second, a threshold slide moves along both.
"""
import json
import sys


def interpolate(points, target, key):
    pts = sorted((p["recall"], p[key]) for p in points if p.get("recall") is not None and p.get(key) is not None)
    for (r0, v0), (r1, v1) in zip(pts, pts[1:]):
        if r0 <= target <= r1 and r1 > r0:
            return v0 + (target - r0) / (r1 - r0) * (v1 - v0)
    return None


def main():
    args = sys.argv[1:]
    recall = None
    if len(args) >= 2 and args[0] == "--recall":
        recall = float(args[1])
        args = args[2:]
    if not args:
        sys.exit(__doc__)
    for path in args:
        with open(path) as f:
            j = json.load(f)
        if "identifiability" not in j:
            sys.exit(f"{path}: no identifiability section (run sonarmap evaluate with --identifiability)")
        ident = j["identifiability"]
        p = ident["phantoms"]
        c = j["classes"]
        best = p["best_phantom_rate"]
        line = (f"{path}: phantom {100 * c['phantom_rate']:.1f} % ({c['phantom']}) at recall {j['recall']['recall']:.3f}; "
                f"identifiable {p['identifiable']} ({p['free_space']} free space, {p['silent_arc']} silent arc, "
                f"{p['silent_beyond_last']} silent beyond the last surface), "
                f"unidentifiable {p['unidentifiable']} ({p['shared']} shared, {p['hidden']} hidden, {p['unseen']} unseen); "
                f"best phantom rate {'n/a' if best is None else f'{100 * best:.1f} %'}")
        if recall is not None:
            sweep = []
            for point, s in zip(j["pr_curve"]["points"], ident["sweep"]):
                denominator = point["occupied"] - point["buried"]
                sweep.append({"recall": point["recall"], "phantom_rate": point["phantom_rate"],
                              "identifiable_rate": s["identifiable"] / denominator if denominator else None,
                              "best_phantom_rate": s["best_phantom_rate"]})
            v = [interpolate(sweep, recall, k) for k in ("phantom_rate", "identifiable_rate", "best_phantom_rate")]
            if None in v:
                line += f"; at recall {recall}: n/a (the sweep does not reach it)"
            else:
                line += (f"; at recall {recall}: phantom {100 * v[0]:.2f} %, identifiable {100 * v[1]:.2f} %, "
                         f"best {100 * v[2]:.2f} %")
        print(line)


if __name__ == "__main__":
    main()
