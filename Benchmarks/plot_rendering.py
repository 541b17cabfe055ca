#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Plot and tabulate the hybrid-rendering benchmark (run with /usr/bin/python3).

    plot_rendering.py OUT_DIR [JSON]

reads OUT_DIR/rendering.json (or the JSON given) and writes into OUT_DIR:
  rendering.png       frame time (median over the orbit) against image error (PSNR against the
                      case's reference, higher is better) for every method of cases 1-3, 8 and 9
                      (8: the level of detail against full resolution; 9: maximum intensity
                      projection), and the frame times of
                      cases 4-7 as bars
  rendering_table.md  the numbers as Markdown tables, with the ratios the issue asks for
Every number comes from the JSON.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "out/benchmarks"
path = sys.argv[2] if len(sys.argv) > 2 else os.path.join(out, "rendering.json")
with open(path) as f:
    data = json.load(f)
cases = {c["case"]: c for c in data["cases"]}


def method(case, name):
    for m in cases.get(case, {}).get("methods", []):
        if m["method"] == name:
            return m
    return None


fig, axes = plt.subplots(1, 2, figsize=(13, 5))
ax = axes[0]
markers = {"ct": "o", "ct_bone": "s", "ct_bone_translucent": "^", "ct_far": "D", "mip": "P"}
for name in ("ct", "ct_bone", "ct_bone_translucent", "ct_far", "mip"):
    if name not in cases:
        continue
    for m in cases[name]["methods"]:
        if "psnr_db" not in m or m["psnr_db"] >= 100:  # the reference itself
            continue
        ours = m["method"].startswith("obuffer")
        ax.scatter(m["median_s"] * 1000, m["psnr_db"], marker=markers[name], s=70,
                   color="tab:blue" if ours else "tab:red")
        ax.annotate("%s: %s" % (name, m["method"]), (m["median_s"] * 1000, m["psnr_db"]),
                    fontsize=7, xytext=(4, 3), textcoords="offset points")
    ref = cases[name]["reference"]
    r = method(name, ref)
    if r:
        ax.axvline(r["median_s"] * 1000, color="0.8", linestyle=":", linewidth=1)
ax.set_xscale("log")
ax.set_xlabel("median frame time over the orbit (ms, log)")
ax.set_ylabel("PSNR against the case's reference (dB)")
ax.set_title("Cases 1-3, 8 and 9: time against error (blue: ours, red: VTK)\n"
             "dotted: the references' own times")
ax.grid(True, which="both", alpha=0.3)

ax = axes[1]
bars = []
for case, names in (("surface", ("obuffer_splats", "obuffer_splats_full_resolution",
                                 "point_gaussian")),
                    ("lut", ("ct_lut_on", "ct_lut_off", "surface_lut_on", "surface_lut_off")),
                    ("skipping", ("skipping_on", "skipping_off", "transparent_bricks_off",
                                  "early_termination_off")),
                    ("transfer_function_edit", ("obuffer_splats", "obuffer_splats_edited",
                                                "fixed_point", "fixed_point_edited"))):
    for n in names:
        m = method(case, n)
        if m:
            bars.append(("%s\n%s" % (case, n), m["median_s"] * 1000))
if bars:
    ax.bar(range(len(bars)), [b[1] for b in bars],
           color=["tab:red" if "point_gaussian" in b[0] or "fixed_point" in b[0] else "tab:blue"
                  for b in bars])
    ax.set_xticks(range(len(bars)))
    ax.set_xticklabels([b[0] for b in bars], fontsize=7, rotation=30, ha="right")
ax.set_ylabel("median frame time (ms)")
ax.set_title("Cases 4-7: surface splats, lookup tables, brick skipping, an edit")
ax.grid(True, axis="y", alpha=0.3)
fig.suptitle("vtkOBufferVolumeMapper, %dx%d, %d views, %d threads (%s)"
             % (data["size"], data["size"], data["views"], data["threads"], data["smp_backend"]))
fig.tight_layout()
fig.savefig(os.path.join(out, "rendering.png"), dpi=110)

lines = ["| case | samples | method | median frame (ms) | min (ms) | splatting (ms) | PSNR (dB) |",
         "|---|---:|---|---:|---:|---:|---:|"]
for c in data["cases"]:
    for m in c["methods"]:
        lines.append("| %s | %s | %s | %.1f | %.1f | %s | %s |" % (
            c["case"], "{:,}".format(c["samples"]) if c["samples"] else "", m["method"],
            m["median_s"] * 1000, m["min_s"] * 1000,
            "%.1f" % (m["median_splat_s"] * 1000) if "median_splat_s" in m else "",
            "%.1f" % m["psnr_db"] if "psnr_db" in m and m["psnr_db"] < 100 else
            ("reference" if "psnr_db" in m else "")))


def ratio(a, b, paired=True):
    """Of medians; for a switch timed in turns (a carries "paired_ratio"), that one too."""
    if not (a and b):
        return "n/a"
    text = "%.2f" % (a["median_s"] / b["median_s"])
    if paired and "paired_ratio" in a:
        text += " (paired %.2f)" % a["paired_ratio"]
    return text


lines += ["", "| ratio | value | target |", "|---|---:|---|"]
o, fp = method("ct", "obuffer_splats"), method("ct", "fixed_point")
lines.append("| (1) ours / FixedPoint, CT | %s | <= 1 at PSNR >= 28 dB |" % ratio(o, fp))
lines.append("| (1) ours / FixedPoint at sample distance 0.25, CT | %s | |"
             % ratio(o, method("ct", "fixed_point_sd0.25")))
lines.append("| (1) ours / GPU ray caster, CT | %s | |" % ratio(o, method("ct", "gpu_ray_cast")))
o2 = method("ct_bone", "obuffer_splats")
lines.append("| (2) ours, CT + opaque bone (ms) | %.1f | <= 100 |" % (o2["median_s"] * 1000 if o2 else -1))
lines.append("| (2) ours / FixedPoint + actor | %s | |" % ratio(o2, method("ct_bone", "fixed_point_actor")))
o3 = method("ct_bone_translucent", "obuffer_splats")
lines.append("| (3) ours, CT + translucent bone (ms) | %.1f | <= 100 |" % (o3["median_s"] * 1000 if o3 else -1))
lines.append("| (3) ours / GPU ray caster with depth peeling | %s | |"
             % ratio(o3, method("ct_bone_translucent", "gpu_ray_cast_depth_peeling")))
o4, pg = method("surface", "obuffer_splats"), method("surface", "point_gaussian")
lines.append("| (4) ours, surface (ms) | %.1f | <= 33 |" % (o4["median_s"] * 1000 if o4 else -1))
lines.append("| (4) vtkPointGaussianMapper / ours (level of detail %s, PSNR %s dB to full resolution) | %s | > 10 |"
             % (o4.get("level", "?") if o4 else "?",
                "%.1f" % o4["psnr_db"] if o4 and "psnr_db" in o4 else "n/a", ratio(pg, o4)))
o4full = method("surface", "obuffer_splats_full_resolution")
lines.append("| (4) ours at full resolution (ms) | %.1f | |"
             % (o4full["median_s"] * 1000 if o4full else -1))
lines.append("| (4) vtkPointGaussianMapper / ours at full resolution | %s | |" % ratio(pg, o4full))
lines.append("| (5) LUT off / on, CT | %s | >= 1.25 |"
             % ratio(method("lut", "ct_lut_off"), method("lut", "ct_lut_on")))
lines.append("| (5) LUT off / on, surface | %s | >= 1.25 |"
             % ratio(method("lut", "surface_lut_off"), method("lut", "surface_lut_on")))
lines.append("| (6) skipping off / on (all three skips) | %s | >= 4 |"
             % ratio(method("skipping", "skipping_off"), method("skipping", "skipping_on")))
lines.append("| (6) transparent-brick skipping alone off / on | %s | |"
             % ratio(method("skipping", "transparent_bricks_off"),
                     method("skipping", "skipping_on")))
lines.append("| (6) early termination alone off / on | %s | |"
             % ratio(method("skipping", "early_termination_off"),
                     method("skipping", "skipping_on")))
edited = "transfer_function_edit"
lines.append("| (7) frame after a transfer-function edit / without, ours, whole CT | %s | |"
             % ratio(method(edited, "obuffer_splats_edited"), method(edited, "obuffer_splats")))
lines.append("| (7) the same, FixedPoint | %s | |"
             % ratio(method(edited, "fixed_point_edited"), method(edited, "fixed_point")))
lines.append("| (7) ours / FixedPoint, frames after an edit | %s | |"
             % ratio(method(edited, "obuffer_splats_edited"), method(edited, "fixed_point_edited"),
                   paired=False))
far, farFull = method("ct_far", "obuffer_splats"), method("ct_far", "obuffer_splats_full_resolution")
lines.append("| (8) CT from afar: full resolution / level of detail %s (PSNR %s dB to full resolution) | %s | |"
             % (far.get("level", "?") if far else "?",
                "%.1f" % far["psnr_db"] if far and "psnr_db" in far else "n/a", ratio(farFull, far)))
lines.append("| (8) CT from afar: ours (level of detail) / FixedPoint | %s | |"
             % ratio(far, method("ct_far", "fixed_point"), paired=False))
mip = method("mip", "obuffer_splats")
lines.append("| (9) MIP, whole CT: ours / FixedPoint (PSNR %s dB to FixedPoint at 0.25) | %s | |"
             % ("%.1f" % mip["psnr_db"] if mip and "psnr_db" in mip else "n/a",
                ratio(mip, method("mip", "fixed_point"), paired=False)))
lines.append("| (9) MIP, whole CT: ours / GPU ray caster | %s | |"
             % ratio(mip, method("mip", "gpu_ray_cast"), paired=False))
with open(os.path.join(out, "rendering_table.md"), "w") as f:
    f.write("\n".join(lines) + "\n")
print("wrote %s and %s" % (os.path.join(out, "rendering.png"), os.path.join(out, "rendering_table.md")))
