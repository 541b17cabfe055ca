#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Plots of the foundation benchmarks (run with /usr/bin/python3, which has matplotlib).

    plot_foundation.py OUT_DIR

reads OUT_DIR/point_conversion_*.json and OUT_DIR/position_storage.json (whichever exist) and
writes next to them:
  point_conversion_<heap>.png  time vs number of points per method, and the speed ratios
                               (locator time / our time; >= 1 meets the target)
  position_storage.png         bytes per sample vs bits per axis per method, one panel per
                               input and resolution
Every number comes from the JSON; nothing is typed in here.
"""
import glob
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def label_of(result):
    if result["method"].startswith("obuffer"):
        return "%s, res %d" % (result["method"].replace("obuffer_", "O-buffer "), result["resolution"])
    if result.get("bins") == "automatic":
        return "vtkStaticPointLocator, automatic bins"
    return "vtkStaticPointLocator, bins = our grid (res %d)" % result["resolution"]


def plot_conversion(path):
    with open(path) as f:
        doc = json.load(f)
    env = doc["environment"]
    series = {}
    ratios = {}
    for entry in doc["inputs"]:
        n = entry["points"]
        for r in entry["results"]:
            series.setdefault(label_of(r), []).append(
                (n, r["time"]["median_s"], r["time"]["min_s"], max(r["time"]["runs_s"]), entry["name"]))
        for s in entry["speed_ratios"]:
            for key, value in s.items():
                if not key.startswith("vs_locator_"):
                    continue
                name = "%s res %d / locator %s" % (
                    s["method"].replace("obuffer_", ""), s["resolution"], key.replace("vs_locator_", ""))
                ratios.setdefault(name, []).append((n, value["of_medians"], value["paired_median"]))

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(15, 6))
    for label, points in sorted(series.items()):
        points.sort()
        xs = [p[0] for p in points]
        ys = [p[1] for p in points]
        lo = [p[1] - p[2] for p in points]
        hi = [p[3] - p[1] for p in points]
        style = "-o" if label.startswith("O-buffer") else "--s"
        ax.errorbar(xs, ys, yerr=[lo, hi], fmt=style, capsize=3, label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("input points")
    ax.set_ylabel("wall time, median of %d runs (s); bars: min..max" % doc["runs"])
    ax.set_title("Point cloud -> structure (heap %s, %s, %d threads)" % (
        env.get("heap_policy", "?"), env.get("smp_backend", "?"), env.get("smp_threads", 0)))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)

    for name, points in sorted(ratios.items()):
        points.sort()
        bx.plot([p[0] for p in points], [p[1] for p in points], "-o", label=name)
    bx.axhline(1.0, color="k", linewidth=1)
    bx.set_xscale("log")
    bx.set_yscale("log")
    bx.set_xlabel("input points")
    bx.set_ylabel("locator build time / our conversion time (median / median)")
    bx.set_title("Speed ratio (>= 1: at least as fast as vtkStaticPointLocator)")
    bx.grid(True, which="both", alpha=0.3)
    bx.legend(fontsize=7)
    fig.tight_layout()
    out = os.path.splitext(path)[0] + ".png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_storage(path):
    with open(path) as f:
        doc = json.load(f)
    inputs = doc["inputs"]
    resolutions = sorted({r["resolution"] for entry in inputs for r in entry["resolutions"]})
    fig, axes = plt.subplots(len(resolutions), len(inputs), figsize=(3.6 * len(inputs), 3.4 * len(resolutions)),
                             squeeze=False, sharey=True)
    for col, entry in enumerate(inputs):
        for row, res in enumerate(resolutions):
            ax = axes[row][col]
            block = next(r for r in entry["resolutions"] if r["resolution"] == res)
            ours = sorted((x["bits_per_axis"], x["bytes_per_sample"]) for x in block["results"]
                          if x["method"] == "obuffer")
            vdb = sorted((x["bits_per_axis"], x["bytes_per_sample"]) for x in block["results"]
                         if x["method"] == "openvdb_points")
            ax.plot([b for b, _ in ours], [v for _, v in ours], "-o", label=".obuf (vtkOBufferWriter)")
            ax.plot([b for b, _ in vdb], [v for _, v in vdb], "-s", label="OpenVDB Points (.vdb)")
            ax.axhline(entry["float_xyz"]["bytes_per_sample"], color="gray", linestyle="--",
                       label="float xyz list (12 B)")
            ax.set_xticks(sorted({b for b, _ in ours + vdb}))
            ax.set_yscale("log")
            ax.grid(True, which="both", alpha=0.3)
            ax.set_title("%s, res %d" % (entry["name"], res), fontsize=9)
            if row == len(resolutions) - 1:
                ax.set_xlabel("bits per axis")
            if col == 0:
                ax.set_ylabel("bytes per sample (file)")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Positions on disk: bytes per sample vs bits per axis")
    fig.tight_layout()
    out = os.path.splitext(path)[0] + ".png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_foundation.py OUT_DIR")
    out_dir = sys.argv[1]
    written = []
    for path in sorted(glob.glob(os.path.join(out_dir, "point_conversion_*.json"))):
        written.append(plot_conversion(path))
    storage = os.path.join(out_dir, "position_storage.json")
    if os.path.exists(storage):
        written.append(plot_storage(storage))
    if not written:
        sys.exit("no benchmark JSON in %s" % out_dir)
    for path in written:
        print(path)


if __name__ == "__main__":
    main()
