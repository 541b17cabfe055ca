#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""A lower bound on the bytes per sample that ANY lossless file of the mesh-sampled point sets
of BenchmarkPositionStorage can take, at 8 and 16 bits per axis, set beside the issue's target
(half of OpenVDB's file).

    position_entropy_bound.py [OUT_DIR] [--data DIR] [--check]

reads OUT_DIR/position_storage.json (default out/benchmarks) for the sets, the resolutions and
OpenVDB's bytes per sample, and writes OUT_DIR/position_entropy_bound.json and .md. --check
first tests the bound on lattices coarse enough for the entropy to be counted from the draws
(it must not be above it; on the bunny it is 0.4 bits below).

The sets "mesh_<n>" are n points drawn independently, uniformly by area, on the bunny mesh
(BenchmarkCommon.h), stored as float32. A file at b bits per axis must give back each point's
quantized position Q(x) exactly (the offset lattice has step q = h / 2^b, h the cell). So:
- H(Q) = E[-log2 P(cell of Q(X))]. The preimage of one quantized value is a box whose side
  along an axis is the float32 rounding interval u of the coordinate where u >= q (one float
  per lattice step at most), else at most q + u; a plane with unit normal n holds at most
  min(sx sy / |nz|, sy sz / |nx|, sx sz / |ny|) of such a box, and the density is 1 / area.
  Hence H(Q) >= E[log2(area / that)], estimated here over SAMPLES draws (standard error printed).
- An unordered set of n such points needs at least n H(Q) - log2(n!) bits (a file may sort
  them any way it likes; that is the most forgetting the order can save).
So no coder, however clever, can store the set in fewer bytes on average. A row whose bound
is above the target cannot meet it. Written by hand: this is arithmetic, not a library task.
"""
import argparse
import json
import math
import os
import sys

import numpy as np
from vtkmodules.vtkFiltersCore import vtkTriangleFilter
from vtkmodules.vtkIOGeometry import vtkOBJReader
from vtkmodules.util.numpy_support import vtk_to_numpy

SAMPLES = 4_000_000


def mesh_triangles(path):
    reader = vtkOBJReader()
    reader.SetFileName(path)
    triangles = vtkTriangleFilter()
    triangles.SetInputConnection(reader.GetOutputPort())
    triangles.PassVertsOff()
    triangles.PassLinesOff()
    triangles.Update()
    mesh = triangles.GetOutput()
    points = vtk_to_numpy(mesh.GetPoints().GetData()).astype(np.float64)
    cells = vtk_to_numpy(mesh.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    return points[cells]  # (triangles, 3 corners, xyz)


def draw(tri, twice, count, seed):
    """count points uniform by area on the triangles, as float32, and each one's triangle."""
    rng = np.random.default_rng(seed)
    pick = np.searchsorted(np.cumsum(twice), rng.random(count) * twice.sum(), side="right")
    pick = np.minimum(pick, len(tri) - 1)
    s = np.sqrt(rng.random(count))[:, None]
    r = rng.random(count)[:, None]
    t = tri[pick]
    return ((1 - s) * t[:, 0] + s * (1 - r) * t[:, 1] + s * r * t[:, 2]).astype(np.float32), pick


def entropy_bound(x, normal, area, q):
    """Per-point lower bound (bits) on H(Q) for points x on planes of unit normals |normal|."""
    u = np.spacing(np.abs(x)).astype(np.float64)  # the rounding interval is at most this wide
    side = np.where(u >= q, u, q + u)
    with np.errstate(divide="ignore"):
        held = np.minimum.reduce([side[:, 0] * side[:, 1] / normal[:, 2],
                                  side[:, 1] * side[:, 2] / normal[:, 0],
                                  side[:, 0] * side[:, 2] / normal[:, 1]])
    return np.log2(area / held)


def check(tri, twice, normal, area, lo, longest):
    """The bound against the entropy counted from 8 M draws, on lattices of 50-200 k cells."""
    count = 8_000_000
    x, pick = draw(tri, twice, count, 1)
    for res, bits in ((32, 2), (64, 2)):
        q = longest / res / 2.0**bits
        k = np.floor((x.astype(np.float64) - lo) / q).astype(np.int64)
        _, counts = np.unique((k[:, 0] * 1000003 + k[:, 1]) * 1000003 + k[:, 2],
                              return_counts=True)
        p = counts / count
        # Miller-Madow: the counted entropy's bias for a finite number of draws
        counted = float(-(p * np.log2(p)).sum()) + (len(counts) - 1) / (2 * count * math.log(2))
        bound = float(entropy_bound(x, normal[pick], area, q).mean())
        print("check: %d^3, %d bits: counted entropy %.3f bits, bound %.3f bits" %
              (res, bits, counted, bound), file=sys.stderr)
        if bound > counted:
            sys.exit("the bound is above the entropy: it is wrong")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="?", default="out/benchmarks")
    parser.add_argument("--data", default="Testing/Data")
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    out, data = args.out, args.data
    storage = json.load(open(os.path.join(out, "position_storage.json")))

    tri = mesh_triangles(os.path.join(data, "meshes", "stanford-bunny.obj"))
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    twice = np.linalg.norm(cross, axis=1)
    keep = twice > 0.0
    tri, cross, twice = tri[keep], cross[keep], twice[keep]
    area = 0.5 * twice.sum()
    normal = np.abs(cross / twice[:, None])
    lo, hi = tri.reshape(-1, 3).min(axis=0), tri.reshape(-1, 3).max(axis=0)
    longest = float((hi - lo).max())
    if args.check:
        check(tri, twice, normal, area, lo, longest)

    # Draws by area, as BenchmarkCommon.h's SampleMesh does (another generator: the bound is a
    # property of the distribution, not of one draw).
    x, pick = draw(tri, twice, SAMPLES, 20030519)
    n = normal[pick]

    rows = []
    for entry in storage["inputs"]:
        if not entry["name"].startswith("mesh_"):
            continue
        count = entry["points"]
        forget = math.lgamma(count + 1) / math.log(2) / count  # log2(n!) / n
        for res in entry["resolutions"]:
            h = longest / res["resolution"]
            vdb = {r["bits_per_axis"]: r["bytes_per_sample"] for r in res["results"]
                   if r["method"] == "openvdb_points"}
            ours = {r["bits_per_axis"]: r["bytes_per_sample"] for r in res["results"]
                    if r["method"] == "obuffer"}
            for bits in (8, 16):
                if bits not in vdb:
                    continue
                bits_point = entropy_bound(x, n, area, h / 2.0**bits)
                entropy = float(bits_point.mean())
                error = float(bits_point.std() / math.sqrt(SAMPLES))
                bound = (entropy - forget) / 8.0
                target = 0.5 * vdb[bits]
                rows.append({
                    "input": entry["name"], "points": count, "resolution": res["resolution"],
                    "bits_per_axis": bits, "entropy_bits_per_point": entropy,
                    "entropy_standard_error_bits": error, "order_saving_bits": forget,
                    "lower_bound_bytes_per_sample": bound,
                    "target_bytes_per_sample": target,
                    "obuffer_bytes_per_sample": ours.get(bits),
                    "openvdb_bytes_per_sample": vdb[bits],
                    "target_reachable": bound < target,
                })

    result = {"benchmark": "position_entropy_bound", "description": __doc__.split("\n\n")[0],
              "mesh_area_world": area, "longest_extent_world": longest, "samples": SAMPLES,
              "rows": rows}
    with open(os.path.join(out, "position_entropy_bound.json"), "w") as f:
        json.dump(result, f, indent=1)
    lines = ["| input | res | bits | any lossless file >= (B/sample) | target: half of OpenVDB | "
             "ours | target reachable at all |", "|---|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        lines.append("| %s | %d | %d | %.2f | %.2f | %.2f | %s |" % (
            r["input"], r["resolution"], r["bits_per_axis"], r["lower_bound_bytes_per_sample"],
            r["target_bytes_per_sample"], r["obuffer_bytes_per_sample"],
            "yes" if r["target_reachable"] else "**no**"))
    with open(os.path.join(out, "position_entropy_bound.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
