#!/usr/bin/env python3
"""Plot the survey run of `sonarmap bench --survey N --survey-csv FILE` (docs/performance.md):
time per frame (running median over 51 frames, CPU and wall) against the frame number, with the map's
size (allocated blocks) on a second axis. Needs python3-matplotlib (not a test dependency).

    python3 scripts/plot_survey.py survey.csv docs/images/survey_time_per_frame.png
"""
import csv
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def running_median(values, half=25):
    return [statistics.median(values[max(0, i - half):i + half + 1]) for i in range(len(values))]


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot_survey.py SURVEY.csv OUT.png")
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    frames = [int(r["frame"]) for r in rows]
    cpu = running_median([float(r["cpu_ms"]) for r in rows])
    wall = running_median([float(r["total_ms"]) for r in rows])
    blocks = [int(r["blocks"]) for r in rows]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(frames, cpu, label="CPU ms per frame (running median, 51 frames)", color="tab:blue")
    ax.plot(frames, wall, label="wall ms per frame (shared machine)", color="tab:gray", alpha=0.6)
    ax.set_xscale("log")
    ax.set_xlabel("frame")
    ax.set_ylabel("ms per frame")
    ax.set_ylim(bottom=0)
    ax2 = ax.twinx()
    ax2.plot(frames, blocks, color="tab:orange", label="allocated blocks (map size)")
    ax2.set_yscale("log")
    ax2.set_ylabel("allocated blocks")
    lines = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    labels = ax.get_legend_handles_labels()[1] + ax2.get_legend_handles_labels()[1]
    ax.legend(lines, labels, loc="upper left", fontsize=8)
    ax.set_title("Cost per frame while the map grows (sonarmap bench --survey)")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
