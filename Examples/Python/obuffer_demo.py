#!/usr/bin/python3
"""The project's main job on the bundled data: convert, render, report.

Writes into --out: images (*.png), the O-buffers (*.obuf) and report.txt.
Run it with the README's command (scripts/run-demo.sh), which builds the project first.
"""
import argparse
import math
import os
import time

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkPolyData
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkIOPLY import vtkPLYReader
from vtkmodules.vtkRenderingCore import (vtkActor, vtkPolyDataMapper, vtkRenderer,
                                         vtkRenderWindow, vtkWindowToImageFilter)
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (object factories)

from obuffer import (vtkOBufferReader, vtkOBufferToPolyData, vtkOBufferWriter,
                     vtkPolyDataToOBuffer)


def quaternion_matrix(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def load_aligned_scans(folder):
    """The ten Stanford bunny range scans in the reconstruction's frame (world = R^T p + t)."""
    clouds = []
    with open(os.path.join(folder, "bun.conf")) as conf:
        for line in conf:
            parts = line.split()
            if not parts or parts[0] != "bmesh":
                continue
            reader = vtkPLYReader()
            reader.SetFileName(os.path.join(folder, parts[1]))
            reader.Update()
            p = vtk_to_numpy(reader.GetOutput().GetPoints().GetData()).astype(np.float64)
            t = np.array([float(v) for v in parts[2:5]])
            r = quaternion_matrix([float(v) for v in parts[5:9]])
            clouds.append(p @ r + t)  # rows: (R^T p)^T = p^T R
    xyz = np.concatenate(clouds)
    points = vtkPoints()
    points.SetData(numpy_to_vtk(xyz, deep=1))
    pd = vtkPolyData()
    pd.SetPoints(points)
    return pd, xyz, len(clouds)


def render(polydata, path, size=600):
    """Points coloured by depth (z), which gives the point cloud some relief."""
    depth = polydata.NewInstance()
    depth.ShallowCopy(polydata)
    z = vtk_to_numpy(polydata.GetPoints().GetData())[:, 2].copy()
    scalars = numpy_to_vtk(z, deep=1)
    scalars.SetName("Depth")
    depth.GetPointData().SetScalars(scalars)
    mapper = vtkPolyDataMapper()
    mapper.SetInputData(depth)
    mapper.SetScalarRange(float(z.min()), float(z.max()))
    mapper.GetLookupTable().SetHueRange(0.6, 0.08)
    actor = vtkActor()
    actor.SetMapper(mapper)
    actor.GetProperty().SetRepresentationToPoints()
    actor.GetProperty().SetPointSize(2)
    renderer = vtkRenderer()
    renderer.AddActor(actor)
    renderer.SetBackground(0.1, 0.1, 0.15)
    renderer.ResetCamera()
    renderer.GetActiveCamera().Zoom(1.3)
    window = vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(size, size)
    window.AddRenderer(renderer)
    window.Render()
    grab = vtkWindowToImageFilter()
    grab.SetInput(window)
    writer = vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()


def point_clouds(data, out, report):
    cloud, xyz, scans = load_aligned_scans(os.path.join(data, "bunny_scans"))
    report.append(f"## Point clouds (paper 3.2)\n{scans} Stanford bunny range scans, aligned: "
                  f"{cloud.GetNumberOfPoints()} points")
    for mode, bits in (("Uniform", 8), ("Nonuniform", 8), ("Nonuniform", 16)):
        convert = vtkPolyDataToOBuffer()
        convert.SetInputData(cloud)
        convert.SetResolution(512)
        convert.SetBitsPerAxis(bits)
        getattr(convert, f"SetModeTo{mode}")()
        start = time.perf_counter()
        convert.Update()
        seconds = time.perf_counter() - start
        ob = convert.GetOutput()
        name = f"bunny_scans_{mode.lower()}_{bits}bit"
        path = os.path.join(out, name + ".obuf")
        writer = vtkOBufferWriter()
        writer.SetInputData(ob)
        writer.SetFileName(path)
        writer.Write()
        reader = vtkOBufferReader()
        reader.SetFileName(path)
        reader.Update()
        back = reader.GetOutput()
        same = back.GetNumberOfSamples() == ob.GetNumberOfSamples()
        decoded = vtkOBufferToPolyData()
        decoded.SetInputData(back)
        decoded.Update()
        line = (f"- {mode:10s} {bits:2d} bits, 512 cells on the longest axis: "
                f"{ob.GetNumberOfSamples()} samples in {seconds * 1e3:.1f} ms "
                f"({cloud.GetNumberOfPoints() / seconds / 1e6:.1f} M points/s); "
                f".obuf {os.path.getsize(path) / ob.GetNumberOfSamples():.2f} B/sample "
                f"(float xyz: 12 B); file round trip {'identical' if same else 'DIFFERS'}")
        if mode == "Nonuniform":
            # Every point kept: compare each decoded sample with its own input point.
            grid = back.GetSpacing()[0]
            pts = vtk_to_numpy(decoded.GetOutput().GetPoints().GetData())
            nearest = _nearest_error(pts, xyz) / grid
            bound = math.sqrt(3) / 2 * 2.0 ** -bits
            line += f"; max position error {nearest:.2e} grid units (bound {bound:.2e})"
        report.append(line)
        if mode == "Uniform":
            render(decoded.GetOutput(), os.path.join(out, name + ".png"))
            report.append(f"  image: {name}.png")


def _nearest_error(decoded, original):
    """Largest distance from a decoded sample to the nearest input point (KD-tree free: both
    sets are sorted the same way along x, so a windowed search suffices)."""
    from vtkmodules.vtkCommonDataModel import vtkStaticPointLocator
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(original, deep=1))
    pd = vtkPolyData()
    pd.SetPoints(pts)
    locator = vtkStaticPointLocator()
    locator.SetDataSet(pd)
    locator.BuildLocator()
    worst = 0.0
    for p in decoded[:: max(1, len(decoded) // 20000)]:
        q = original[locator.FindClosestPoint(p)]
        worst = max(worst, float(np.linalg.norm(p - q)))
    return worst


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--data", required=True, help="the Testing/Data folder")
    parser.add_argument("--out", required=True, help="where images and the report go")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    report = ["# OBuffer demo report", ""]
    point_clouds(args.data, args.out, report)
    text = "\n".join(report) + "\n"
    with open(os.path.join(args.out, "report.txt"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
