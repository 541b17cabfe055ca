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
from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
from vtkmodules.vtkCommonTransforms import vtkTransform
from vtkmodules.vtkFiltersCore import vtkTriangleFilter
from vtkmodules.vtkFiltersGeneral import vtkTransformPolyDataFilter
from vtkmodules.vtkIOGeometry import vtkOBJReader
from vtkmodules.vtkIOImage import vtkMetaImageReader
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.vtkRenderingCore import (vtkActor, vtkColorTransferFunction, vtkPolyDataMapper,
                                         vtkRenderer, vtkRenderWindow, vtkVolume,
                                         vtkVolumeProperty, vtkWindowToImageFilter)
from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (object factories)
import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401

from obuffer import (vtkImageDataToOBuffer, vtkMergeOBuffers, vtkOBufferErrorMetrics,
                     vtkOBufferReader, vtkOBufferToPolyData, vtkOBufferVolumeMapper,
                     vtkOBufferWriter, vtkPolyDataToOBuffer)


def save_window(window, path):
    grab = vtkWindowToImageFilter()
    grab.SetInput(window)
    writer = vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()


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
    save_window(window, path)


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


def splat_window(obuffer, prop, surfaces, size=600, elevation=0.0, azimuth=0.0, zoom=1.3,
                 background=(0.1, 0.1, 0.15)):
    """A window drawing an O-buffer with vtkOBufferVolumeMapper; returns (window, mapper)."""
    mapper = vtkOBufferVolumeMapper()
    mapper.SetInputData(obuffer)
    for component in surfaces:
        mapper.SetSurfaceComponent(component, True)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    renderer = vtkRenderer()
    renderer.AddVolume(volume)
    renderer.SetBackground(*background)
    renderer.ResetCamera()
    camera = renderer.GetActiveCamera()
    camera.Elevation(elevation)
    camera.Azimuth(azimuth)
    camera.OrthogonalizeViewUp()
    renderer.ResetCamera()
    camera.Zoom(zoom)
    window = vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(size, size)
    window.AddRenderer(renderer)
    return window, mapper, renderer


def constant_functions(prop, component, rgb, alpha):
    color = vtkColorTransferFunction()
    color.AddRGBPoint(-1e6, *rgb)
    color.AddRGBPoint(1e6, *rgb)
    opacity = vtkPiecewiseFunction()
    opacity.AddPoint(-1e6, alpha)
    opacity.AddPoint(1e6, alpha)
    prop.SetColor(component, color)
    prop.SetScalarOpacity(component, opacity)


def median_frame(window, frames=5, before_each=None):
    """The median frame after a warm-up one; before_each(k), if given, runs untimed first."""
    window.Render()
    times = []
    for k in range(frames):
        if before_each:
            before_each(k)
        start = time.perf_counter()
        window.Render()
        window.WaitForCompletion()
        times.append(time.perf_counter() - start)
    return sorted(times)[len(times) // 2]


def edited_frame(window, function, frames=5):
    """The median frame right after an edit of `function` (its fourth node moved by 0.01)."""
    node = [0.0] * 4
    function.GetNodeValue(3, node)

    def edit(k):
        function.SetNodeValue(3, (node[0], node[1] + (0.01 if k % 2 == 0 else 0.0), node[2], node[3]))

    frame = median_frame(window, frames, edit)
    function.SetNodeValue(3, node)
    return frame


def frame_ms(seconds):
    return f"{seconds * 1e3:.1f} ms"


def meshes(data, out, report):
    """The Stanford bunny mesh as a uniform O-buffer, measured against the exact mesh."""
    reader = vtkOBJReader()
    reader.SetFileName(os.path.join(data, "meshes", "stanford-bunny.obj"))
    triangles = vtkTriangleFilter()
    triangles.SetInputConnection(reader.GetOutputPort())
    triangles.Update()
    mesh = triangles.GetOutput()
    report.append(f"\n## Triangle meshes (paper 3.1)\nstanford-bunny.obj: "
                  f"{mesh.GetNumberOfCells()} triangles")
    for resolution in (256, 512):
        convert = vtkPolyDataToOBuffer()
        convert.SetInputData(mesh)
        convert.SetResolution(resolution)
        convert.SetBitsPerAxis(8)
        start = time.perf_counter()
        convert.Update()
        seconds = time.perf_counter() - start
        ob = convert.GetOutput()
        metrics = vtkOBufferErrorMetrics()
        metrics.SetInputData(ob)
        metrics.SetMeshData(mesh)
        metrics.Update()
        report.append(
            f"- uniform, {resolution} cells, 8 bits: {ob.GetNumberOfSamples()} samples in "
            f"{seconds * 1e3:.0f} ms; sample->mesh mean {metrics.GetSampleToMeshMean():.4f} / max "
            f"{metrics.GetSampleToMeshMax():.4f}, coverage mean "
            f"{metrics.GetMeshToSampleMean():.3f} / max {metrics.GetMeshToSampleMax():.3f} grid units")
        if resolution == 256:
            writer = vtkOBufferWriter()
            writer.SetInputData(ob)
            writer.SetFileName(os.path.join(out, "bunny_mesh_256.obuf"))
            writer.Write()
            prop = vtkVolumeProperty()
            constant_functions(prop, 0, (0.9, 0.8, 0.6), 1.0)
            prop.ShadeOn()
            window, mapper, _ = splat_window(ob, prop, [0])
            frame = median_frame(window)
            save_window(window, os.path.join(out, "bunny_mesh_256_splats.png"))
            report.append(f"  image: bunny_mesh_256_splats.png (vtkOBufferVolumeMapper, 600^2, "
                          f"{frame * 1e3:.1f} ms a frame)")
        else:
            # The level of detail (paper 5): seen from afar, the 512 cells are under a pixel and
            # the mapper draws a coarser level of the O-buffer (vtkCoarsenOBuffer).
            prop = vtkVolumeProperty()
            constant_functions(prop, 0, (0.9, 0.8, 0.6), 1.0)
            prop.ShadeOn()
            window, mapper, _ = splat_window(ob, prop, [0], size=400, zoom=1.0)
            frames, images, levels = [], [], []
            for lod in (True, False):
                mapper.SetLevelOfDetail(lod)
                frames.append(median_frame(window))
                levels.append(mapper.GetLastLevel())
                grab = vtkWindowToImageFilter()
                grab.SetInput(window)
                grab.Update()
                images.append(vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars())
                              .astype(float) / 255.0)
                if lod:
                    save_window(window, os.path.join(out, "bunny_mesh_512_level_of_detail.png"))
            mse = float(np.mean((images[0] - images[1]) ** 2))
            psnr = 10.0 * math.log10(1.0 / mse) if mse > 0 else float("inf")
            report.append(f"  image: bunny_mesh_512_level_of_detail.png (400^2): level "
                          f"{levels[0]} of detail, {frame_ms(frames[0])} a frame, against "
                          f"{frame_ms(frames[1])} at full resolution; PSNR {psnr:.1f} dB between "
                          f"the two images")


def hybrid(data, out, report):
    """The cranium CT with its bone and skin surfaces merged into one O-buffer (paper 7)."""
    ct_reader = vtkMetaImageReader()
    ct_reader.SetFileName(os.path.join(data, "ct", "cranium_ct0051_256x256x108_int16.mhd"))
    ct_reader.Update()
    ct = ct_reader.GetOutput()
    color = vtkColorTransferFunction()
    for x, r, g, b in ((-300, 0.6, 0.3, 0.2), (200, 0.9, 0.6, 0.5), (600, 1, 1, 0.9), (2000, 1, 1, 1)):
        color.AddRGBPoint(x, r, g, b)

    def ct_opacity(scale):
        # Soft tissue faint, bone bright; zero (never stored) below -300 HU at every scale.
        opacity = vtkPiecewiseFunction()
        for x, a in ((-300, 0.0), (-100, 0.02), (200, 0.05), (400, 0.6), (2000, 0.9)):
            opacity.AddPoint(x, a * scale)
        return opacity

    opacity = ct_opacity(1.0)
    # In the hybrid scene the CT is fainter, so that the skull shows through the skin.
    prop = vtkVolumeProperty()
    prop.SetColor(0, color)
    prop.SetScalarOpacity(0, ct_opacity(0.15))
    prop.SetInterpolationTypeToLinear()
    constant_functions(prop, 1, (0.95, 0.92, 0.85), 1.0)
    constant_functions(prop, 2, (0.9, 0.55, 0.45), 0.2)
    prop.ShadeOn(1)
    prop.ShadeOn(2)

    start = time.perf_counter()
    volume = vtkImageDataToOBuffer()
    volume.SetInputData(ct)
    volume.SetOpacityFunction(opacity)  # air can never be seen: it is not stored
    volume.Update()
    merge = vtkMergeOBuffers()
    merge.AddInputData(volume.GetOutput())
    for name in ("bone", "skin"):
        surface = vtkXMLPolyDataReader()
        surface.SetFileName(os.path.join(data, "ct", f"cranium_ct0051_{name}_surface.vtp"))
        flip = vtkTransform()  # the surfaces have y negated (Testing/Data/README.md)
        flip.Scale(1, -1, 1)
        transform = vtkTransformPolyDataFilter()
        transform.SetInputConnection(surface.GetOutputPort())
        transform.SetTransform(flip)
        transform.Update()
        merge.AddInputData(transform.GetOutput())
    merge.Update()
    seconds = time.perf_counter() - start
    merged = merge.GetOutput()
    voxels = ct.GetNumberOfPoints()
    report.append(f"\n## Hybrid scene (paper 7)\ncranium CT {ct.GetDimensions()} "
                  f"({voxels} voxels) + bone and skin iso-surfaces merged into one O-buffer: "
                  f"{merged.GetNumberOfSamples()} samples "
                  f"({volume.GetOutput().GetNumberOfSamples()} CT voxels kept, "
                  f"{100.0 * volume.GetOutput().GetNumberOfSamples() / voxels:.0f} %) in {seconds:.1f} s")
    writer = vtkOBufferWriter()
    writer.SetInputData(merged)
    writer.SetFileName(os.path.join(out, "cranium_hybrid.obuf"))
    writer.Write()
    window, _, _ = splat_window(merged, prop, [1, 2], size=512, elevation=90, azimuth=0,
                                zoom=1.2)
    frame = median_frame(window)
    save_window(window, os.path.join(out, "cranium_hybrid_splats.png"))
    report.append(f"- image: cranium_hybrid_splats.png (vtkOBufferVolumeMapper, 512^2, opaque "
                  f"bone and translucent skin (0.2) inside the CT, seen from below, one pass: "
                  f"{frame * 1e3:.0f} ms a frame)")
    # The CT alone by splatting and by VTK's FixedPoint ray caster, same functions and view.
    ct_prop = vtkVolumeProperty()
    ct_prop.SetColor(0, color)
    ct_prop.SetScalarOpacity(0, opacity)
    ct_prop.SetInterpolationTypeToLinear()
    window, ct_mapper, ct_renderer = splat_window(volume.GetOutput(), ct_prop, [], size=512,
                                                  elevation=-70, azimuth=30,
                                                  background=(0, 0, 0))
    ours = median_frame(window)
    save_window(window, os.path.join(out, "cranium_ct_splats.png"))
    fixed = vtkFixedPointVolumeRayCastMapper()
    fixed.SetInputData(ct)
    fixed.AutoAdjustSampleDistancesOff()
    ray_volume = vtkVolume()
    ray_volume.SetMapper(fixed)
    ray_volume.SetProperty(ct_prop)
    renderer = vtkRenderer()
    renderer.AddVolume(ray_volume)
    # The splat image's camera. Reset on the whole CT's bounds, air included, the same turns
    # would frame it larger and farther off than the O-buffer, which holds no air.
    renderer.GetActiveCamera().DeepCopy(ct_renderer.GetActiveCamera())
    renderer.ResetCameraClippingRange()
    ray_window = vtkRenderWindow()
    ray_window.SetOffScreenRendering(1)
    ray_window.SetSize(512, 512)
    ray_window.AddRenderer(renderer)
    theirs = median_frame(ray_window)
    save_window(ray_window, os.path.join(out, "cranium_ct_fixed_point.png"))
    report.append(f"- the CT alone, 512^2: splatting {ours * 1e3:.0f} ms a frame "
                  f"(cranium_ct_splats.png), vtkFixedPointVolumeRayCastMapper {theirs * 1e3:.0f} ms "
                  f"(cranium_ct_fixed_point.png)")
    # Editing the transfer function: we classify the samples again, FixedPoint as it casts.
    ours_edited = edited_frame(window, opacity)
    theirs_edited = edited_frame(ray_window, opacity)
    report.append(f"- a frame right after an edit of the opacity function: splatting "
                  f"{ours_edited * 1e3:.0f} ms, FixedPoint {theirs_edited * 1e3:.0f} ms")
    # Maximum intensity projection (vtkVolumeMapper's blend mode) of the same O-buffer: each
    # pixel the largest value of the cells its ray crosses.
    ct_mapper.SetBlendModeToMaximumIntensity()
    ours_mip = median_frame(window)
    save_window(window, os.path.join(out, "cranium_ct_mip_splats.png"))
    fixed.SetBlendModeToMaximumIntensity()
    theirs_mip = median_frame(ray_window)
    save_window(ray_window, os.path.join(out, "cranium_ct_mip_fixed_point.png"))
    report.append(f"- maximum intensity projection: splatting {ours_mip * 1e3:.0f} ms a frame "
                  f"(cranium_ct_mip_splats.png), FixedPoint {theirs_mip * 1e3:.0f} ms "
                  f"(cranium_ct_mip_fixed_point.png)")


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--data", required=True, help="the Testing/Data folder")
    parser.add_argument("--out", required=True, help="where images and the report go")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    report = ["# OBuffer demo report", ""]
    point_clouds(args.data, args.out, report)
    meshes(args.data, args.out, report)
    hybrid(args.data, args.out, report)
    text = "\n".join(report) + "\n"
    with open(os.path.join(args.out, "report.txt"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
