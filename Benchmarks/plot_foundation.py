#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Plots of the foundation benchmarks (run with /usr/bin/python3, which has matplotlib).

    plot_foundation.py OUT_DIR

reads OUT_DIR/point_conversion_*.json, OUT_DIR/position_storage.json and
OUT_DIR/position_entropy_bound.md (whichever exist) and
writes next to them:
  point_conversion_<heap>.png  time vs number of points per method, and the speed ratios
                               (locator time / our time; >= 1 meets the target)
  position_storage.png         bytes per sample vs bits per axis per method, one panel per
                               input and resolution
  summary.md                   the tables of Benchmarks/README.md, from the same JSON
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
    # The scans are real range data; the other inputs are samples of the mesh.
    for entry in doc["inputs"]:
        if not entry["name"].startswith("mesh_"):
            for axis in (ax, bx):
                axis.axvline(entry["points"], color="gray", linestyle=":", linewidth=1)
                axis.annotate(entry["name"], (entry["points"], 0.02), xycoords=("data", "axes fraction"),
                              rotation=90, fontsize=8, color="gray", ha="right")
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


def conversion_table(path):
    with open(path) as f:
        doc = json.load(f)
    env = doc["environment"]
    lines = ["Heap `%s`, %s %d threads, first touch %.0f MB/s, load average at start %s; median of %d rounds." % (
        env.get("heap_policy"), env.get("smp_backend"), env.get("smp_threads"), env.get("first_touch_MB_per_s", 0),
        "/".join("%.1f" % x for x in env.get("load_average_at_start", [])), doc["runs"]), ""]
    lines.append("| input | points | ours: mode, res | ours Mpts/s | locator auto Mpts/s | locator our grid Mpts/s "
                 "| ratio vs auto (medians / paired) | ratio vs our grid | target |")
    lines.append("|---|---:|---|---:|---:|---:|---:|---:|---|")
    for entry in doc["inputs"]:
        n = entry["points"]
        speed = {}
        for r in entry["results"]:
            key = (r["method"], r.get("bins"), r.get("resolution", 0))
            speed[key] = r["points_per_second"] / 1e6
        auto = speed.get(("vtkStaticPointLocator", "automatic", 0))
        for s in entry["speed_ratios"]:
            res = s["resolution"]
            ours = speed[(s["method"], None, res)]
            grid = speed.get(("vtkStaticPointLocator", "our_grid", res))
            va = s.get("vs_locator_automatic")
            vg = s.get("vs_locator_our_grid")
            lines.append("| %s | %d | %s %d | %.2f | %s | %s | %s | %s | %s |" % (
                entry["name"], n, s["method"].replace("obuffer_", ""), res, ours,
                "%.2f" % auto if auto else "-", "%.3f" % grid if grid else "-",
                "%.2f / %.2f" % (va["of_medians"], va["paired_median"]) if va else "-",
                "%.0f" % vg["of_medians"] if vg else "-", "met" if s["target_met"] else "**missed**"))
    return "\n".join(lines)


def storage_table(path):
    with open(path) as f:
        doc = json.load(f)
    lines = ["| input | res | .obuf 4 bit | .obuf 8 bit | .obuf 16 bit | OpenVDB 8 bit | OpenVDB 16 bit "
             "| ours/VDB 8 | ours/VDB 16 | ours/12 B (4, 8, 16) | target (<= 0.5) |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---|"]
    for entry in doc["inputs"]:
        for block in entry["resolutions"]:
            ours = {x["bits_per_axis"]: x["bytes_per_sample"] for x in block["results"] if x["method"] == "obuffer"}
            vdb = {x["bits_per_axis"]: x["bytes_per_sample"] for x in block["results"]
                   if x["method"] == "openvdb_points"}
            ratio = {x["bits_per_axis"]: x for x in block["ratios"]}

            def cell(d, b):
                return "%.2f" % d[b] if b in d else "-"

            met = [ratio[b].get("target_met") for b in (8, 16) if b in ratio and "target_met" in ratio[b]]
            lines.append("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                entry["name"], block["resolution"], cell(ours, 4), cell(ours, 8), cell(ours, 16), cell(vdb, 8),
                cell(vdb, 16),
                "%.2f" % ratio[8]["obuffer_over_openvdb"] if 8 in ratio and "obuffer_over_openvdb" in ratio[8] else "-",
                "%.2f" % ratio[16]["obuffer_over_openvdb"] if 16 in ratio and "obuffer_over_openvdb" in ratio[16]
                else "-",
                ", ".join("%.2f" % (ours[b] / 12.0) for b in sorted(ours)),
                "8: %s, 16: %s" % tuple("met" if m else "**missed**" for m in met) if len(met) == 2 else "-"))
    return "\n".join(lines)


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
    summary = []
    for path in sorted(glob.glob(os.path.join(out_dir, "point_conversion_*.json"))):
        summary += ["### %s" % os.path.basename(path), "", conversion_table(path), ""]
    if os.path.exists(storage):
        summary += ["### position_storage.json", "", storage_table(storage), ""]
    bound = os.path.join(out_dir, "position_entropy_bound.md")
    if os.path.exists(bound):
        summary += ["### position_entropy_bound.json (the least any lossless file can take)", "",
                    open(bound).read()]
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write("\n".join(summary))
    written.append(os.path.join(out_dir, "summary.md"))
    for path in written:
        print(path)


if __name__ == "__main__":
    main()
