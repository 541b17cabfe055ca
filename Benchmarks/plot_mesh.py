#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Plots of the mesh benchmark (run with /usr/bin/python3, which has matplotlib).

    plot_mesh.py OUT_DIR [JSON ...]

reads OUT_DIR/mesh.json (or the JSON files given) and writes into OUT_DIR:
  mesh_<name>.png      per mesh: time against sample->mesh max error, time against coverage
                       mean, one point per resolution and one line per method (ours at each
                       bit count, vtkQuadricClustering on its output vertices); and time against
                       resolution for every method, OpenVDB included (a level set has no samples,
                       so it has no point in the error panels)
  mesh_nonuniform.png  the nonuniform O-buffer against the uniform ones at twice and at the
                       same resolution: samples, and each error in base-grid units
  mesh_table.md        the numbers as Markdown tables (times, ratios, errors, samples, bytes;
                       scaling; nonuniform comparison), for the README and reports
Every number comes from the JSON; nothing is typed in here.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLES = {
    "obuffer_uniform": dict(marker="o", linestyle="-"),
    "vtkQuadricClustering": dict(marker="s", linestyle="--", color="tab:red"),
    "openvdb_meshToLevelSet": dict(marker="^", linestyle=":", color="tab:purple"),
}
BIT_COLOURS = {4: "tab:orange", 5: "tab:green", 8: "tab:blue"}


def label_of(result):
    if result["method"] == "obuffer_uniform":
        return "O-buffer (ours), %d bits" % result["bits_per_axis"]
    if result["method"] == "vtkQuadricClustering":
        return "vtkQuadricClustering (its vertices)"
    if result["method"] == "openvdb_meshToLevelSet":
        return "OpenVDB meshToLevelSet"
    return result["method"]


def style_of(result):
    style = dict(STYLES.get(result["method"], dict(marker="x", linestyle="-")))
    if result["method"] == "obuffer_uniform":
        style["color"] = BIT_COLOURS.get(result["bits_per_axis"], None)
    return style


def positive(value):
    return value is not None and isinstance(value, (int, float)) and value > 0 and math.isfinite(value)


def plot_mesh(mesh, env, out_dir, source):
    series = {}
    for block in mesh["resolutions"]:
        for result in block["results"]:
            entry = series.setdefault(label_of(result), {"style": style_of(result), "points": []})
            errors = result.get("errors") or {}
            entry["points"].append({
                "resolution": block["resolution"],
                "time": result["time"]["median_s"],
                "time_min": result["time"]["min_s"],
                "time_max": result["time"]["max_s"],
                "s2m_max": (errors.get("sample_to_mesh") or {}).get("max") if errors.get("valid") else None,
                "cov_mean": (errors.get("coverage") or {}).get("mean") if errors.get("valid") else None,
                "hole": errors.get("has_hole", False),
            })
    fig, axes = plt.subplots(1, 3, figsize=(19, 6.2))
    panels = [("s2m_max", "sample -> mesh max error (grid units, log)", "log"),
              ("cov_mean", "coverage mean, mesh -> nearest sample (grid units)", "linear")]
    for ax, (key, xlabel, xscale) in zip(axes[:2], panels):
        for label, entry in sorted(series.items()):
            pts = [p for p in entry["points"] if positive(p[key]) and positive(p["time"])]
            if not pts:
                continue
            pts.sort(key=lambda p: p["resolution"])
            ax.plot([p[key] for p in pts], [p["time"] for p in pts], label=label, **entry["style"])
            for p in pts:
                ax.annotate("%d%s" % (p["resolution"], " hole" if p["hole"] else ""), (p[key], p["time"]),
                            textcoords="offset points", xytext=(4, 4), fontsize=7)
        ax.set_xscale(xscale)
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("time, median of runs (s)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    ax = axes[2]
    for label, entry in sorted(series.items()):
        pts = sorted((p for p in entry["points"] if positive(p["time"])), key=lambda p: p["resolution"])
        if not pts:
            continue
        xs = [p["resolution"] for p in pts]
        ys = [p["time"] for p in pts]
        lo = [p["time"] - p["time_min"] for p in pts]
        hi = [p["time_max"] - p["time"] for p in pts]
        style = dict(entry["style"])
        ax.errorbar(xs, ys, yerr=[lo, hi], label=label, capsize=3, **style)
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("resolution (cells along the longest axis)")
    ax.set_ylabel("time (s): median, bars = min..max of runs")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    skipped = [s for block in mesh["resolutions"] for s in block.get("skipped", [])]
    note = ""
    if skipped:
        note = "\nnot run: " + "; ".join(
            "%s at %d" % (s["method"], block["resolution"])
            for block in mesh["resolutions"] for s in block.get("skipped", []))
    fig.suptitle("%s (%s triangles): conversion time against error, %s, %s thread(s), heap %s; %s%s" % (
        mesh["name"], format(mesh["triangles"], ","), env.get("cpu", "?"), env.get("smp_threads", "?"),
        env.get("heap_policy", "?"), os.path.basename(source), note), fontsize=10)
    fig.tight_layout()
    path = os.path.join(out_dir, "mesh_%s.png" % mesh["name"])
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("wrote", path)


def plot_nonuniform(doc, out_dir):
    nu = doc.get("nonuniform")
    if not nu:
        return
    comparison = nu["comparison"]
    entries = [("nonuniform %d^3 (e <= %g, L <= %d)" % (comparison["nonuniform_base"]["resolution"],
                                                       nu["maximum_error"], nu["maximum_level"]),
                comparison["nonuniform_base"]),
               ("uniform %d^3 (errors / 2)" % comparison["uniform_fine"]["resolution"], comparison["uniform_fine"]),
               ("uniform %d^3" % comparison["uniform_base"]["resolution"], comparison["uniform_base"])]
    measures = [("sample->mesh mean", lambda e: e["errors"]["sample_to_mesh"]["mean"]),
                ("sample->mesh max", lambda e: e["errors"]["sample_to_mesh"]["max"]),
                ("coverage mean", lambda e: e["errors"]["coverage"]["mean"]),
                ("coverage max", lambda e: e["errors"]["coverage"]["max"]),
                ("SplatError max", lambda e: e.get("splat_error_max"))]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(15, 5.5), gridspec_kw={"width_ratios": [1, 2.2]})
    colours = ["tab:blue", "tab:orange", "tab:gray"]
    ax.bar(range(len(entries)), [e["samples"] for _, e in entries], color=colours)
    ax.set_xticks(range(len(entries)))
    ax.set_xticklabels([name for name, _ in entries], rotation=12, fontsize=8)
    ax.set_ylabel("samples")
    for i, (_, e) in enumerate(entries):
        ax.annotate(format(e["samples"], ","), (i, e["samples"]), ha="center", va="bottom", fontsize=8)
    width = 0.8 / len(entries)
    for k, (name, e) in enumerate(entries):
        values = [f(e) for _, f in measures]
        xs = [i + (k - 1) * width for i in range(len(measures))]
        bx.bar([x for x, v in zip(xs, values) if positive(v)], [v for v in values if positive(v)],
               width=width, color=colours[k], label=name)
    bx.axhline(nu["maximum_error"], color="k", linestyle="--", linewidth=1,
               label="MaximumError %g" % nu["maximum_error"])
    bx.set_xticks(range(len(measures)))
    bx.set_xticklabels([m for m, _ in measures])
    bx.set_yscale("log")
    bx.set_ylabel("error in %d-grid units (base grid)" % nu["base_resolution"])
    bx.grid(True, axis="y", which="both", alpha=0.3)
    bx.legend(fontsize=8)
    fig.suptitle("%s: nonuniform O-buffer against uniform ones (8 bits per axis)" % nu["name"], fontsize=10)
    fig.tight_layout()
    path = os.path.join(out_dir, "mesh_nonuniform.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("wrote", path)


def fmt(value, spec="%.3g"):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return spec % value


def write_table(doc, out_dir):
    lines = []
    env = doc["environment"]
    lines.append("Run: %s, VTK %s, OpenVDB %s, %s threads (%s), heap %s; sources: %s" % (
        env.get("cpu"), env.get("vtk_version"), env.get("openvdb_version"), env.get("smp_threads"),
        env.get("smp_backend"), env.get("heap_policy"), env.get("source_state") or "-"))
    lines.append("Load average at start %s, at end %s; total %.0f s." % (
        env.get("load_average_at_start"), doc.get("load_average_at_end"), doc.get("total_seconds", float("nan"))))
    lines.append("")
    lines.append("| mesh | res | method | bits | time s (median) | QC/ours | VDB/ours | samples | "
                 "s->m mean | s->m max | cov mean | cov max | memory B | .obuf B | .obuf pos-only B |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for mesh in doc["meshes"]:
        for block in mesh["resolutions"]:
            ratios = {r["bits_per_axis"]: r for r in block.get("speed_ratios", [])}
            for r in block["results"]:
                e = r.get("errors") or {}
                s2m = e.get("sample_to_mesh") or {}
                cov = e.get("coverage") or {}
                ratio = ratios.get(r.get("bits_per_axis"), {})
                qc = (ratio.get("vs_vtkQuadricClustering") or {}).get("of_medians")
                vdb = (ratio.get("vs_openvdb_meshToLevelSet") or {}).get("of_medians")
                samples = r.get("samples", r.get("measured_vertices", r.get("active_voxels")))
                name = {"obuffer_uniform": "ours", "vtkQuadricClustering": "QC (vertices)",
                        "openvdb_meshToLevelSet": "OpenVDB (active voxels)"}.get(r["method"], r["method"])
                if r.get("failed"):
                    name += " FAILED"
                lines.append("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s%s | %s | %s | %s |" % (
                    mesh["name"], block["resolution"], name, r.get("bits_per_axis", "-"),
                    fmt(r["time"]["median_s"]), fmt(qc, "%.2f"), fmt(vdb, "%.2f"),
                    format(samples, ",") if samples is not None else "-",
                    fmt(s2m.get("mean"), "%.4f"), fmt(s2m.get("max"), "%.4f"),
                    fmt(cov.get("mean"), "%.3f"), fmt(cov.get("max"), "%.3f"),
                    " (hole)" if e.get("has_hole") else "",
                    format(r["memory_bytes"], ",") if "memory_bytes" in r else "-",
                    format(r["obuf_bytes"], ",") if "obuf_bytes" in r else "-",
                    format(r["obuf_positions_only_bytes"], ",") if "obuf_positions_only_bytes" in r else "-"))
            for s in block.get("skipped", []):
                lines.append("| %s | %d | %s not run: %s | | | | | | | | | | | | |" % (
                    mesh["name"], block["resolution"], s["method"], s["reason"]))
    sc = doc.get("scaling")
    if sc:
        lines.append("")
        times = [r["time"]["median_s"] for r in sc["results"]]
        lines.append("Scaling at %d^3, %d bits: %s %s triangles %.3f s, %s %s triangles %.3f s; time ratio %.2f "
                     "(paired %.2f, CPU %.2f) for %.0fx the triangles; target <= %.1f: %s." % (
                         sc["resolution"], sc["bits_per_axis"], sc["meshes"][0]["name"],
                         format(sc["meshes"][0]["triangles"], ","), times[0], sc["meshes"][1]["name"],
                         format(sc["meshes"][1]["triangles"], ","), times[1], sc["time_ratio"]["of_medians"],
                         sc["time_ratio"]["paired_median"], sc["time_ratio"]["cpu_of_medians"],
                         sc["triangle_ratio"], sc["target_time_ratio_at_most"], "met" if sc["target_met"] else "not met"))
    nu = doc.get("nonuniform")
    if nu:
        c = nu["comparison"]
        lines.append("")
        lines.append("Nonuniform on %s, base %d^3, MaximumError %g, MaximumLevel %d, %d bits (errors in %d-grid units):" % (
            nu["name"], nu["base_resolution"], nu["maximum_error"], nu["maximum_level"], nu["bits_per_axis"],
            nu["base_resolution"]))
        lines.append("")
        lines.append("| O-buffer | samples | time s | SplatError max | s->m mean | s->m max | cov mean | cov max |")
        lines.append("|---|---|---|---|---|---|---|---|")
        for key, title in (("nonuniform_base", "nonuniform %d^3" % nu["base_resolution"]),
                           ("uniform_fine", "uniform %d^3 (errors / 2)" % c["uniform_fine"]["resolution"]),
                           ("uniform_base", "uniform %d^3" % nu["base_resolution"])):
            x = c[key]
            e = x["errors"]
            lines.append("| %s | %s | %s | %s | %.4f | %.4f | %.3f | %.3f |" % (
                title, format(x["samples"], ","), fmt(x.get("time_median_s")), fmt(x.get("splat_error_max"), "%.4f"),
                e["sample_to_mesh"]["mean"], e["sample_to_mesh"]["max"], e["coverage"]["mean"], e["coverage"]["max"]))
        lines.append("")
        lines.append("Fewer samples than uniform %d^3: %s (ratio %.3f). Within %g: %s." % (
            c["uniform_fine"]["resolution"], c["fewer_samples_than_uniform_fine"], c["samples_over_uniform_fine"],
            nu["maximum_error"], ", ".join("%s %s" % (k, "yes" if v else "no") for k, v in c["reaches_maximum_error"].items())))
    path = os.path.join(out_dir, "mesh_table.md")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote", path)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out_dir = sys.argv[1]
    sources = sys.argv[2:] or [os.path.join(out_dir, "mesh.json")]
    for source in sources:
        with open(source) as f:
            doc = json.load(f)
        for mesh in doc["meshes"]:
            plot_mesh(mesh, doc["environment"], out_dir, source)
        plot_nonuniform(doc, out_dir)
        write_table(doc, out_dir)


if __name__ == "__main__":
    main()
