"""ParaView test of the "O-Buffer Splats" representation, run by pvpython (CMakeLists.txt here).

With the real ParaView (plugin manager, proxies, render view, colour map editor's transfer
functions) and the plugin under test:
 (a) the Stanford bunny mesh (meshes/stanford-bunny.obj, ParaView's OBJ reader), coloured by
     height with ParaView's Elevation filter, becomes an O-buffer with Mesh To O-Buffer
     (Uniform, Resolution 128, 8 bits); "O-Buffer Splats" is an entry of its Representation
     combo and its default representation, and also the default for the same O-buffer read
     back from a .obuf file by the O-Buffer Reader and for Merge O-Buffers of it and a range
     scan (which it draws whole);
 (b) Solid Color: every splatted pixel has the chosen colour (up to shading), and the splats
     cover the bunny's share of the image;
 (c) coloured by the point array "Elevation": the representation uses the colour and opacity
     transfer functions that paraview.simple's GetColorTransferFunction and
     GetOpacityTransferFunction return (the ones the colour map editor edits); editing them (a
     preset, and an opacity function that hides the lower part and makes a band translucent)
     changes the image the way it should: the lower rows empty, bricks there skipped as
     transparent, the preset's colours present; the image is compared with the baseline
     ParaViewOBufferSplats.png (vtkTesting, --threshold);
 (d) with translucent geometry in the view and ParaView's default depth peeling for volumes,
     the splats are drawn after the peeling (SplatsDrawnInOverlay) and the image equals the
     one with depth peeling for volumes off;
 (e) O-Buffer Splats on polygonal data that is not an O-buffer gives an error and draws no
     splats;
 (f) a volume (the Wavelet through Volume To O-Buffer) with BlendMode Maximum Intensity shows
     the largest value's colour where the ray meets the peak, and differs from Composite.
A representation that draws nothing fails (b), (c) and the baseline comparison. Any failed
check makes pvpython exit non-zero, so ctest reports the test as failed.
"""
import os
import sys

import numpy

# pvpython may not put the script's folder on the path, as python does.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paraview_test_support import (
    check, collect_errors, compare_with_baseline, finish, parse_arguments, read_png,
    take_errors, thresholded_error,
)

args = parse_arguments()

from paraview.simple import (
    ColorBy, CreateView, CreateWriter, Elevation, GetColorTransferFunction,
    GetOpacityTransferFunction, LoadPlugin, OpenDataFile, Render, SaveScreenshot, Show, Sphere,
)
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkImagingCore import vtkImageDifference

collect_errors()

SIZE = 400
# White: vtkImageDifference only counts a pixel's channels that differ by more than 105 of 255,
# and against ParaView's default blue-grey the dark Viridis colours would not, so an empty
# image would pass the comparison; against white every colour of the bunny does (checked below).
BACKGROUND = [1.0, 1.0, 1.0]


def render_view():
    view = CreateView("RenderView")
    view.ViewSize = [SIZE, SIZE]
    view.OrientationAxesVisibility = 0
    view.Background = BACKGROUND
    view.UseColorPaletteForBackground = 0
    return view


def screenshot(view, name):
    """Render `view` into temp-dir/name; return (file, image as float RGB array, top row first)."""
    path = os.path.join(args.temp_dir, name)
    SaveScreenshot(path, view, ImageResolution=[SIZE, SIZE])
    image = read_png(path).GetOutput()
    width, height, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(height, width, -1)
    return path, pixels[::-1, :, :3].astype(float) / 255.0


def foreground(pixels):
    """Pixels that differ from the background (splats or geometry)."""
    background = numpy.array(BACKGROUND)
    return numpy.abs(pixels - background).max(axis=2) > 0.03


def empty_image_error(name):
    """vtkImageDifference's error between the baseline and an image of the background only."""
    baseline = os.path.join(args.baseline_dir, name)
    if not os.path.isfile(baseline):
        return float("nan")
    reader = read_png(baseline)
    empty = vtkImageData()
    empty.DeepCopy(reader.GetOutput())
    colours = vtk_to_numpy(empty.GetPointData().GetScalars())
    colours[:, :3] = numpy.round(numpy.array(BACKGROUND) * 255.0)
    empty.Modified()
    difference = vtkImageDifference()
    difference.SetInputData(empty)
    difference.SetImageData(reader.GetOutput())
    difference.Update()
    return difference.GetThresholdedError()


def compare(path, name):
    passed, error = compare_with_baseline(path, name, args)
    # The comparison must be able to fail: an image without splats is far from the baseline.
    empty = empty_image_error(name)
    check(empty > 10.0 * args.threshold,
          "an image of the background alone is only %g from the baseline (threshold %g)"
          % (empty, args.threshold))
    print("(c) %s compared with the baseline: error %g, threshold %g: %s (background alone: %g)"
          % (name, error, args.threshold, "passed" if passed else "FAILED",
             empty), flush=True)


def statistics(display):
    """The representation's information properties after the last render."""
    display.SMProxy.UpdatePropertyInformation()
    names = ("NumberOfSplatSamples", "NumberOfSamplesSplatted", "NumberOfBricks",
             "NumberOfBricksTransparent", "NumberOfBricksCulled", "SplatsDrawnInOverlay")
    return {n: display.SMProxy.GetProperty(n).GetElement(0) for n in names}


if not os.path.isfile(args.plugin):
    print("FAILED: no plugin file " + args.plugin)
    sys.exit(1)
LoadPlugin(args.plugin, remote=False, ns=globals())
MeshToOBuffer = globals()["MeshToOBuffer"]

# ---------------------------------------------------------------------------------------------
# (a) The bunny mesh, coloured by height, as an O-buffer; the default representation.
mesh = OpenDataFile(os.path.join(args.data, "meshes", "stanford-bunny.obj"))
mesh.UpdatePipeline()
bounds = mesh.GetDataInformation().GetBounds()
mesh_points = mesh.GetDataInformation().GetNumberOfPoints()
check(mesh_points == 35947, "the OBJ reader gives %d points, expected 35947" % mesh_points)
height = Elevation(Input=mesh, LowPoint=[0.0, bounds[2], 0.0], HighPoint=[0.0, bounds[3], 0.0],
                   ScalarRange=[0.0, 1.0])
obuffer = MeshToOBuffer(Input=height, Mode="Uniform", Resolution=128, BitsPerAxis=8)
obuffer.UpdatePipeline()
for error in take_errors():
    check(False, "Mesh To O-Buffer: " + error)
info = obuffer.GetDataInformation()
samples = info.GetNumberOfPoints()
point_info = info.GetPointDataInformation()
elevation_info = point_info.GetArrayInformation("Elevation")
check(samples > 20000, "the O-buffer has %d samples, expected more than 20000" % samples)
check(elevation_info is not None, "the O-buffer lacks the point array Elevation")
check(point_info.GetArrayInformation("Normals") is not None, "the O-buffer lacks Normals")
elevation_range = elevation_info.GetComponentRange(0) if elevation_info else (0.0, 1.0)
check(elevation_range[0] < 0.02 and elevation_range[1] > 0.98,
      "Elevation spans %s, expected about [0, 1]" % (elevation_range,))

view = render_view()
display = Show(obuffer, view)
check("O-Buffer Splats" in display.GetProperty("Representation").Available,
      "O-Buffer Splats is not in the Representation combo: %s"
      % display.GetProperty("Representation").Available)
check(display.Representation == "O-Buffer Splats",
      "the default representation of Mesh To O-Buffer's output is %s, expected O-Buffer Splats"
      % display.Representation)

obuf_file = os.path.join(args.temp_dir, "ParaViewOBufferSplats.obuf")
if os.path.exists(obuf_file):
    os.remove(obuf_file)
writer = CreateWriter(obuf_file, obuffer)
writer.UpdatePipeline()
reader = OpenDataFile(obuf_file)
check(reader is not None and reader.GetXMLName() == "OBufferReader",
      "the .obuf file is not opened by the O-Buffer Reader")
if reader is not None:
    reader_view = render_view()
    reader_display = Show(reader, reader_view)
    check(reader_display.Representation == "O-Buffer Splats",
          "the default representation of the O-Buffer Reader's output is %s, expected O-Buffer "
          "Splats" % reader_display.Representation)
# Merge O-Buffers (the mesh's O-buffer and a range scan converted on the way): two sources.
MergeOBuffers = globals()["MergeOBuffers"]
scan = OpenDataFile(os.path.join(args.data, "bunny_scans", "bun000.ply"))
merged = MergeOBuffers(Input=[obuffer, scan])
merged.UpdatePipeline()
for error in take_errors():
    check(False, "Merge O-Buffers: " + error)
merged_samples = merged.GetDataInformation().GetNumberOfPoints()
merge_view = render_view()
merged_display = Show(merged, merge_view)
check(merged_display.Representation == "O-Buffer Splats",
      "the default representation of Merge O-Buffers' output is %s, expected O-Buffer Splats"
      % merged_display.Representation)
merged_display.ColorArrayName = ["POINTS", ""]
merge_view.ResetCamera()
Render(merge_view)
merged_stats = statistics(merged_display)
check(merged_samples > samples and merged_stats["NumberOfSplatSamples"] == merged_samples,
      "the merged O-buffer has %d samples, the representation drew %d"
      % (merged_samples, merged_stats["NumberOfSplatSamples"]))
check(merged_stats["NumberOfSamplesSplatted"] > 0, "no sample of the merged O-buffer was splatted")
print("(a) %d samples, Elevation %s; O-Buffer Splats is the default for Mesh To O-Buffer, the "
      "reader and Merge O-Buffers (%d samples)" % (samples, elevation_range, merged_samples),
      flush=True)

camera = view.GetActiveCamera()
view.ResetCamera()
camera.Azimuth(-30.0)
camera.Elevation(15.0)
view.ResetCamera()

# ---------------------------------------------------------------------------------------------
# (b) Solid Color.
display.ColorArrayName = ["POINTS", ""]
display.DiffuseColor = [1.0, 0.6, 0.2]
display.AmbientColor = [1.0, 0.6, 0.2]
Render(view)
_, solid = screenshot(view, "ParaViewOBufferSplatsSolid.png")
covered = foreground(solid)
coverage = covered.mean()
check(coverage > 0.15,
      "Solid Color: the splats cover %.3f of the image, expected > 0.15" % coverage)
lit = covered & (solid.max(axis=2) > 0.2)
if check(lit.sum() > 1000, "Solid Color: only %d lit pixels" % lit.sum()):
    # Shading scales the colour: every lit pixel is a multiple of (1, 0.6, 0.2), up to the
    # specular highlight (none here) and 8-bit rounding.
    ratio_g = solid[lit][:, 1] / solid[lit][:, 0]
    ratio_b = solid[lit][:, 2] / solid[lit][:, 0]
    check(numpy.median(numpy.abs(ratio_g - 0.6)) < 0.03
          and numpy.median(numpy.abs(ratio_b - 0.2)) < 0.03,
          "Solid Color: the pixels are not the chosen colour (median g/r %.3f, b/r %.3f)"
          % (numpy.median(ratio_g), numpy.median(ratio_b)))
stats = statistics(display)
check(stats["NumberOfSplatSamples"] == samples,
      "the representation drew %d samples, the O-buffer has %d"
      % (stats["NumberOfSplatSamples"], samples))
check(stats["NumberOfSamplesSplatted"] > 0, "no sample was splatted")
check(stats["NumberOfBricksTransparent"] == 0, "Solid Color skipped %d bricks as transparent"
      % stats["NumberOfBricksTransparent"])
print("(b) Solid Color: coverage %.3f, statistics %s" % (coverage, stats), flush=True)

# ---------------------------------------------------------------------------------------------
# (c) Coloured by Elevation, through the colour map editor's transfer functions.
ColorBy(display, ("POINTS", "Elevation"))
display.RescaleTransferFunctionToDataRange(False, True)
lut = GetColorTransferFunction("Elevation")
pwf = GetOpacityTransferFunction("Elevation")
check(display.LookupTable is not None and display.LookupTable.SMProxy == lut.SMProxy,
      "the representation's LookupTable is not GetColorTransferFunction('Elevation')")
check(display.ScalarOpacityFunction is not None
      and display.ScalarOpacityFunction.SMProxy == pwf.SMProxy,
      "the representation's ScalarOpacityFunction is not GetOpacityTransferFunction('Elevation')")
# Fully opaque first: the colour map alone.
pwf.Points = [0.0, 1.0, 0.5, 0.0, 1.0, 1.0, 0.5, 0.0]
Render(view)
opaque_file, opaque = screenshot(view, "ParaViewOBufferSplatsOpaque.png")
opaque_covered = foreground(opaque)
check(abs(opaque_covered.mean() - coverage) < 0.02,
      "coloured by Elevation (opaque) the coverage is %.3f, Solid Color gave %.3f"
      % (opaque_covered.mean(), coverage))
# Cool to Warm: blue at the bottom, red at the top.
rows = numpy.nonzero(opaque_covered.any(axis=1))[0]
top_rows, bottom_rows = rows[: len(rows) // 5], rows[-len(rows) // 5:]
top = opaque[top_rows][opaque_covered[top_rows]].mean(axis=0)
bottom = opaque[bottom_rows][opaque_covered[bottom_rows]].mean(axis=0)
check(top[0] > top[2] and bottom[2] > bottom[0],
      "Cool to Warm by height: expected red above (got %s) and blue below (got %s)" % (top, bottom))

# The edits a user makes in the colour map editor: a preset, and an opacity function that hides
# the lowest 30 % of the height, makes 30-50 % translucent and the rest opaque. (A surface
# sample's opacity is that of its disk; the disks of one surface overlap, about three deep
# here, so the band's 0.15 shows as about 0.4, and the front and back surfaces add up.)
lut.ApplyPreset("Viridis (matplotlib)", True)
pwf.Points = [0.0, 0.0, 0.5, 0.0,
              0.3, 0.0, 0.5, 0.0,
              0.301, 0.15, 0.5, 0.0,
              0.5, 0.15, 0.5, 0.0,
              0.501, 1.0, 0.5, 0.0,
              1.0, 1.0, 0.5, 0.0]
Render(view)
edited_file, edited = screenshot(view, "ParaViewOBufferSplats.png")
for error in take_errors():
    check(False, "rendering: " + error)
edited_covered = foreground(edited)
stats = statistics(display)
check(edited_covered.mean() < opaque_covered.mean() - 0.02,
      "the opacity function did not hide the lower part: coverage %.3f, opaque %.3f"
      % (edited_covered.mean(), opaque_covered.mean()))
lowest = rows[-len(rows) // 10:]
check(edited_covered[lowest].mean() < 0.25 * max(opaque_covered[lowest].mean(), 1e-9),
      "the lowest tenth of the bunny is still drawn (%.3f of its opaque coverage)"
      % (edited_covered[lowest].mean() / max(opaque_covered[lowest].mean(), 1e-9)))
check(stats["NumberOfBricksTransparent"] > 0,
      "no brick was skipped as transparent although the opacity function hides 30 % of the height")
# Viridis: no red, green/yellow and blue-purple present (Cool to Warm had strong reds).
drawn = edited[edited_covered]
check(drawn.size > 0 and (drawn[:, 0] > drawn[:, 1] + 0.25).mean() < 0.01,
      "the Viridis preset did not replace the red of Cool to Warm")
check(drawn.size > 0 and (drawn[:, 1] > drawn[:, 2] + 0.1).mean() > 0.05,
      "the Viridis preset's green and yellow are missing")
print("(c) edited transfer functions: coverage %.3f (opaque %.3f), statistics %s"
      % (edited_covered.mean(), opaque_covered.mean(), stats), flush=True)
compare(edited_file, "ParaViewOBufferSplats.png")

# ---------------------------------------------------------------------------------------------
# (d) Translucent geometry in the view: with depth peeling for volumes (ParaView's default) the
# splats are drawn after the peeling, as with it off.
ball = Sphere(Center=[(bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2,
                      (bounds[4] + bounds[5]) / 2],
              Radius=0.3 * (bounds[3] - bounds[2]), ThetaResolution=48, PhiResolution=48)
ball_display = Show(ball, view)
ball_display.ColorArrayName = ["POINTS", ""]
ball_display.DiffuseColor = [0.2, 0.9, 0.2]
ball_display.Opacity = 0.4
check(view.DepthPeeling == 1 and view.DepthPeelingForVolumes == 1,
      "the render view does not peel volumes by default")
Render(view)
peeled_file, peeled = screenshot(view, "ParaViewOBufferSplatsPeeled.png")
peeled_stats = statistics(display)
view.DepthPeelingForVolumes = 0
Render(view)
unpeeled_file, _ = screenshot(view, "ParaViewOBufferSplatsUnpeeled.png")
unpeeled_stats = statistics(display)
view.DepthPeelingForVolumes = 1
check(peeled_stats["SplatsDrawnInOverlay"] == 1,
      "inside depth peeling the splats were not drawn in the overlay step")
check(unpeeled_stats["SplatsDrawnInOverlay"] == 0,
      "without depth peeling for volumes the splats were not drawn in the volume pass")
peel_error = thresholded_error(peeled_file, unpeeled_file)
check(peel_error <= args.threshold,
      "with translucent geometry, depth peeling for volumes changes the image by %g (threshold %g)"
      % (peel_error, args.threshold))
check(abs(foreground(peeled).mean() - edited_covered.mean()) < 0.1,
      "with a translucent ball the image coverage is %.3f, without %.3f"
      % (foreground(peeled).mean(), edited_covered.mean()))
print("(d) translucent ball: splats drawn in the overlay step; peeled vs unpeeled error %g"
      % peel_error, flush=True)
ball_display.Visibility = 0

# ---------------------------------------------------------------------------------------------
# (e) Not an O-buffer: an error, no splats.
mesh_view = render_view()
mesh_display = Show(mesh, mesh_view)
take_errors()
print("(e) O-Buffer Splats on the plain mesh: the error that follows is expected", flush=True)
mesh_display.SetRepresentationType("O-Buffer Splats")
Render(mesh_view)
errors = take_errors()
check(any("not one" in e for e in errors),
      "O-Buffer Splats on a mesh gave no error naming the problem: %s" % errors)
mesh_stats = statistics(mesh_display)
check(mesh_stats["NumberOfSplatSamples"] == 0,
      "O-Buffer Splats drew %d samples of a plain mesh" % mesh_stats["NumberOfSplatSamples"])

# ---------------------------------------------------------------------------------------------
# (f) Blend mode: a volume (ParaView's Wavelet through Volume To O-Buffer), coloured by RTData
# with Cool to Warm and an opacity ramp. With Maximum Intensity the centre pixel shows the
# largest value along its ray (near the Wavelet's peak, at its centre): the map's red end,
# almost opaque; composited it mixes the colours along the ray (a pale grey-pink here).
VolumeToOBuffer = globals()["VolumeToOBuffer"]
wavelet_source = globals()["Wavelet"]()
volume = VolumeToOBuffer(Input=wavelet_source, Scalars=["POINTS", "RTData"])
volume.UpdatePipeline()
for error in take_errors():
    check(False, "Volume To O-Buffer: " + error)
volume_view = render_view()
volume_display = Show(volume, volume_view)
check(volume_display.Representation == "O-Buffer Splats",
      "the default representation of Volume To O-Buffer's output is %s"
      % volume_display.Representation)
check("Maximum Intensity" in volume_display.GetProperty("BlendMode").Available,
      "BlendMode offers %s" % volume_display.GetProperty("BlendMode").Available)
ColorBy(volume_display, ("POINTS", "RTData"))
volume_display.RescaleTransferFunctionToDataRange(False, True)
rt_lut = GetColorTransferFunction("RTData")
rt_lut.ApplyPreset("Cool to Warm", True)
rt_range = volume.GetDataInformation().GetPointDataInformation().GetArrayInformation(
    "RTData").GetComponentRange(0)
rt_pwf = GetOpacityTransferFunction("RTData")
rt_pwf.Points = [rt_range[0], 0.0, 0.5, 0.0, rt_range[1], 1.0, 0.5, 0.0]
volume_view.ResetCamera()
blended = {}
for mode in ("Composite", "Maximum Intensity"):
    volume_display.BlendMode = mode
    Render(volume_view)
    name = "ParaViewOBufferSplats%s.png" % mode.replace(" ", "")
    blended[mode] = screenshot(volume_view, name)
    check(statistics(volume_display)["NumberOfSamplesSplatted"] > 0,
          "%s: no sample was splatted" % mode)
for error in take_errors():
    check(False, "blend modes: " + error)
centre = {mode: pixels[SIZE // 2, SIZE // 2] for mode, (_, pixels) in blended.items()}
mip = centre["Maximum Intensity"]
check(mip[0] > 0.6 and mip[0] > mip[1] + 0.3 and mip[0] > mip[2] + 0.3,
      "Maximum Intensity: the centre pixel %s is not of Cool to Warm's red end" % mip)
check(thresholded_error(blended["Composite"][0], blended["Maximum Intensity"][0])
      > 10.0 * args.threshold, "Maximum Intensity drew the same image as Composite")
print("(f) blend modes: centre pixel composite %s, maximum intensity %s"
      % (centre["Composite"], mip), flush=True)

finish()
