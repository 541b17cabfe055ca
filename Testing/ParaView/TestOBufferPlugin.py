"""ParaView test of the OBuffer plugin, run by pvpython (see CMakeLists.txt here).

It checks, with ParaView's own plugin manager, proxies, data information, views and VTK:
 (a) the built plugin loads with LoadPlugin, and its proxies exist only afterwards;
 (b) every proxy that plugin.xml declares can be created by name, has the VTK class and the
     properties the XML gives it, and pushes its defaults to the VTK object without an error;
 (c) "Mesh To O-Buffer" (Nonuniform, Resolution 128, 8 bits) on bun000.ply read by ParaView's
     PLY reader: ParaView's data information reports 40,256 points and the PLY's bounds within
     the quantization error bound sqrt(3)/2 * 2^-bits * spacing (OBufferGrid.h);
 (d) the data type choice of DESIGN.md: the spreadsheet view shows the per-sample arrays (CSV
     export, one row per sample); a standard filter (Calculator, then Pass Arrays) keeps the
     O-buffer structure, and "O-Buffer To Points" after them still adopts it; the input domains
     accept O-buffers and reject a bare point cloud; writer and reader factories pick the .obuf
     proxies and a file written by one reads back the same;
 (e) the O-buffer's default representation is O-Buffer Splats; it renders in a render view as
     Point Gaussian, and the decoded points render with the Points representation; both images
     are compared with the baselines by vtkTesting (ParaView's VTK). (O-Buffer Splats itself:
     TestOBufferSplatsRepresentation.py.)
Any failure raises, so pvpython exits non-zero and ctest reports the test as failed.
"""
import csv
import math
import os
import sys
import xml.etree.ElementTree as ElementTree

# pvpython may not put the script's folder on the path, as python does.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paraview_test_support import (
    check, collect_errors, compare_with_baseline, finish, take_errors, parse_arguments,
)

args = parse_arguments(plugin_xml=True)

from paraview import servermanager
from paraview.simple import (
    Calculator, ColorBy, CreateView, CreateWriter, ExportView,
    LoadPlugin, OpenDataFile, PassArrays, PLYReader, Render, SaveScreenshot, Show,
)

collect_errors()

pxm = servermanager.ProxyManager()

# ---------------------------------------------------------------------------------------------
# (a) The plugin loads through ParaView's plugin manager.
xml_root = ElementTree.parse(args.plugin_xml).getroot()
declared = []  # (group, name, element)
for group in xml_root.findall("ProxyGroup"):
    for element in group:
        if element.tag in ("SourceProxy", "WriterProxy", "Proxy", "RepresentationProxy"):
            declared.append((group.get("name"), element.get("name"), element))
check(len(declared) >= 4, "plugin.xml declares %d proxies, expected at least 4" % len(declared))

for group, name, _ in declared:
    if not check(pxm.GetProxyDefinition(group, name) is None,
                 "%s/%s exists before the plugin is loaded" % (group, name)):
        sys.exit(1)

if not os.path.isfile(args.plugin):
    print("FAILED: no plugin file " + args.plugin)
    sys.exit(1)
LoadPlugin(args.plugin, remote=False, ns=globals())  # raises if the plugin manager refuses it

plugin_manager = servermanager.vtkSMProxyManager.GetProxyManager().GetPluginManager()
information = plugin_manager.GetLocalInformation()
loaded = [information.GetPluginName(i) for i in range(information.GetNumberOfPlugins())
          if information.GetPluginLoaded(i)]
check("OBuffer" in loaded, "the plugin manager does not list OBuffer as loaded: %s" % loaded)
for group, name, _ in declared:
    if not check(pxm.GetProxyDefinition(group, name) is not None,
                 "%s/%s does not exist after LoadPlugin" % (group, name)):
        sys.exit(1)
print("(a) plugin loaded: %s; %d proxies defined" % (args.plugin, len(declared)), flush=True)

# ---------------------------------------------------------------------------------------------
# (b) Every declared proxy can be created and pushes its defaults to its VTK object.
take_errors()
for group, name, element in declared:
    proxy = pxm.SMProxyManager.NewProxy(group, name)
    if not check(proxy is not None, "cannot create %s/%s" % (group, name)):
        continue
    check(proxy.GetVTKClassName() == element.get("class"),
          "%s/%s has class %s, plugin.xml says %s"
          % (group, name, proxy.GetVTKClassName(), element.get("class")))
    for prop in element:
        if prop.tag.endswith("Property") and prop.get("name"):
            check(proxy.GetProperty(prop.get("name")) is not None,
                  "%s/%s lacks property %s" % (group, name, prop.get("name")))
    check(bool(proxy.GetDocumentation().GetShortHelp()),
          "%s/%s has no short help" % (group, name))
    proxy.UpdateVTKObjects()  # pushes every property's default through its command
    proxy.UpdatePropertyInformation()  # calls the information properties' getters
    for error in take_errors():
        check(False, "%s/%s: %s" % (group, name, error))
    proxy.UnRegister(None)
print("(b) created every proxy of plugin.xml: %s" % [n for _, n, _ in declared], flush=True)

# ---------------------------------------------------------------------------------------------
# (c) Mesh To O-Buffer on a real range scan, seen through ParaView's data information.
ply_file = os.path.join(args.data, "bunny_scans", "bun000.ply")
ply = PLYReader(registrationName="bun000.ply", FileNames=[ply_file])
ply.UpdatePipeline()
ply_info = ply.GetDataInformation()
ply_bounds = ply_info.GetBounds()
check(ply_info.GetNumberOfPoints() == 40256,
      "the PLY reader gives %d points, expected 40256" % ply_info.GetNumberOfPoints())

resolution, bits = 128, 8
# The functions paraview.simple made from the plugin's labels, as a user calls them.
MeshToOBuffer = globals()["MeshToOBuffer"]
OBufferToPoints = globals()["OBufferToPoints"]
obuffer = MeshToOBuffer(registrationName="bun000.obuffer", Input=ply)
obuffer.Mode = "Nonuniform"
obuffer.Resolution = resolution
obuffer.BitsPerAxis = bits
obuffer.UpdatePipeline()
for error in take_errors():
    check(False, "Mesh To O-Buffer: " + error)
info = obuffer.GetDataInformation()
check(info.GetDataSetTypeAsString() == "vtkPolyData",
      "ParaView sees the O-buffer as %s, expected vtkPolyData" % info.GetDataSetTypeAsString())
check(info.GetNumberOfPoints() == 40256,
      "the O-buffer has %d samples, expected 40256 (Nonuniform keeps every point)"
      % info.GetNumberOfPoints())
check(info.GetNumberOfCells() == 0, "the O-buffer has %d cells, expected none"
      % info.GetNumberOfCells())

# The grid as the O-buffer's field data reports it, against the fitted-grid rule.
field = info.GetFieldDataInformation()


def field_range(name):
    """[smallest, largest] value of a field array over its tuples and components."""
    array = field.GetArrayInformation(name)
    if not check(array is not None, "field array %s missing" % name):
        return [float("nan"), float("nan")]
    ranges = [array.GetComponentRange(c) for c in range(array.GetNumberOfComponents())]
    return [min(r[0] for r in ranges), max(r[1] for r in ranges)]


spacing = field_range("OBufferSpacing")
longest = max(ply_bounds[1] - ply_bounds[0], ply_bounds[3] - ply_bounds[2],
              ply_bounds[5] - ply_bounds[4])
expected_spacing = longest / resolution
check(all(abs(s - expected_spacing) <= 1e-9 * expected_spacing for s in spacing),
      "OBufferSpacing spans %s, expected %.10g on every axis (Resolution %d)"
      % (spacing, expected_spacing, resolution))
check(field_range("OBufferBitsPerAxis") == [bits, bits], "OBufferBitsPerAxis is not %d" % bits)
offsets_info = info.GetPointDataInformation().GetArrayInformation("OBufferOffsets")
check(offsets_info is not None and offsets_info.GetNumberOfComponents() == 3,
      "the point array OBufferOffsets with 3 components is missing")
check(offsets_info is not None and offsets_info.GetDataTypeAsString() == "unsigned char",
      "OBufferOffsets is %s, expected unsigned_char for %d bits"
      % (offsets_info and offsets_info.GetDataTypeAsString(), bits))

bound = math.sqrt(3.0) / 2.0 * 2.0 ** -bits * expected_spacing
obuffer_bounds = info.GetBounds()
worst = max(abs(a - b) for a, b in zip(obuffer_bounds, ply_bounds))
check(worst <= bound,
      "O-buffer bounds %s differ from the PLY's %s by %g, more than the quantization bound %g"
      % (obuffer_bounds, ply_bounds, worst, bound))
# A coarser level of it (Coarsen O-Buffer): fewer samples on cells twice as large, within the
# scan's bounds grown by one coarse cell (a coarse sample stays in the cell of its samples).
CoarsenOBuffer = globals()["CoarsenOBuffer"]
coarse = CoarsenOBuffer(registrationName="bun000.coarse", Input=obuffer)
coarse.UpdatePipeline()
for error in take_errors():
    check(False, "Coarsen O-Buffer: " + error)
coarse_info = coarse.GetDataInformation()
check(0 < coarse_info.GetNumberOfPoints() < 40256 / 2,
      "Coarsen O-Buffer gives %d samples, expected between 1 and half of 40256"
      % coarse_info.GetNumberOfPoints())
coarse_array = coarse_info.GetFieldDataInformation().GetArrayInformation("OBufferSpacing")
coarse_spacing = [v for c in range(coarse_array.GetNumberOfComponents() if coarse_array else 0)
                  for v in coarse_array.GetComponentRange(c)]
check(len(coarse_spacing) > 0, "the coarse O-buffer has no OBufferSpacing")
check(all(abs(s - 2 * expected_spacing) <= 1e-9 * expected_spacing for s in coarse_spacing),
      "the coarse spacing is %s, expected %.10g" % (coarse_spacing, 2 * expected_spacing))
coarse_bounds = coarse_info.GetBounds()
check(all(coarse_bounds[2 * a] >= ply_bounds[2 * a] - 2 * expected_spacing and
          coarse_bounds[2 * a + 1] <= ply_bounds[2 * a + 1] + 2 * expected_spacing
          for a in range(3)),
      "the coarse samples' bounds %s leave the scan's %s by more than one coarse cell"
      % (coarse_bounds, ply_bounds))
print("(c) 40256 samples; bounds within %.3g of the PLY's (bound %.3g = sqrt(3)/2 * 2^-%d * %.4g)"
      % (worst, bound, bits, expected_spacing), flush=True)

# ---------------------------------------------------------------------------------------------
# (d) The data type choice: spreadsheet, standard filters, domains, writer and reader.
spreadsheet = CreateView("SpreadSheetView")
spreadsheet.FieldAssociation = "Point Data"
Show(obuffer, spreadsheet)
spreadsheet.Update()
csv_file = os.path.join(args.temp_dir, "ParaViewOBufferSpreadSheet.csv")
if os.path.exists(csv_file):
    os.remove(csv_file)
ExportView(csv_file, view=spreadsheet)
with open(csv_file, newline="") as handle:
    rows = list(csv.reader(handle))
header, body = rows[0], rows[1:]
check(len(body) == 40256, "the spreadsheet has %d rows, expected 40256" % len(body))
for column in ("OBufferOffsets_0", "OBufferOffsets_1", "OBufferOffsets_2", "OBufferLocalIndex",
               "Points_0", "Points_1", "Points_2"):
    check(column in header, "the spreadsheet lacks the column %s: %s" % (column, header))
if all(c in header for c in ("Points_0", "Points_1", "Points_2")):
    columns = [header.index("Points_%d" % a) for a in range(3)]
    outside = 0
    for row in body:
        for a, c in enumerate(columns):
            x = float(row[c])
            if x < ply_bounds[2 * a] - bound or x > ply_bounds[2 * a + 1] + bound:
                outside += 1
    check(outside == 0, "%d spreadsheet coordinates lie outside the PLY's bounds" % outside)
print("(d) spreadsheet: %d rows, columns %s" % (len(body), header), flush=True)

calculator = Calculator(Input=obuffer, ResultArrayName="Height", Function="coordsY")
passed = PassArrays(Input=calculator)
passed.PointDataArrays = ["Height", "OBufferOffsets", "OBufferLocalIndex"]
passed.FieldDataArrays = ["OBufferOrigin", "OBufferSpacing", "OBufferDimensions",
                          "OBufferBitsPerAxis", "OBufferBrickKeys", "OBufferBrickStarts"]
passed.UpdatePipeline()
passed_info = passed.GetDataInformation()
check(passed_info.GetNumberOfPoints() == 40256, "Calculator + Pass Arrays changed the samples")
check(passed_info.GetPointDataInformation().GetArrayInformation("OBufferOffsets") is not None,
      "OBufferOffsets did not survive Calculator + Pass Arrays")

points = OBufferToPoints(Input=passed)
points.UpdatePipeline()
for error in take_errors():
    check(False, "O-Buffer To Points after Calculator + Pass Arrays: " + error)
points_info = points.GetDataInformation()
check(points_info.GetNumberOfPoints() == 40256 and points_info.GetNumberOfCells() == 40256,
      "O-Buffer To Points gave %d points and %d cells, expected 40256 and 40256 vertices"
      % (points_info.GetNumberOfPoints(), points_info.GetNumberOfCells()))
check(points_info.GetPointDataInformation().GetArrayInformation("Height") is not None,
      "O-Buffer To Points lost the Calculator's array")
check(points_info.GetPointDataInformation().GetArrayInformation("OBufferOffsets") is None,
      "O-Buffer To Points kept OBufferOffsets although PassOBufferArrays is off")
worst_decoded = max(abs(a - b) for a, b in zip(points_info.GetBounds(), obuffer_bounds))
check(worst_decoded <= 1e-12 * longest,
      "decoded bounds %s differ from the O-buffer's %s" % (points_info.GetBounds(), obuffer_bounds))

# A plain point cloud without the structure: O-Buffer To Points must refuse it, with an error.
print("(d) O-Buffer To Points on the bare point cloud: the error that follows is expected",
      flush=True)
refused = OBufferToPoints(Input=ply)
refused.UpdatePipeline()
check(refused.GetDataInformation().GetNumberOfPoints() == 0,
      "O-Buffer To Points made output from a point cloud without the O-buffer arrays")
check(len(take_errors()) > 0, "O-Buffer To Points refused a bare point cloud without an error")

# The input domains, as the Filters menu uses them.
input_property = points.SMProxy.GetProperty("Input")
type_domain = input_property.GetDomain("input_type")
array_domain = input_property.GetDomain("obuffer_offsets")
check(type_domain.IsInDomain(obuffer.SMProxy, 0) == 1, "DataTypeDomain refuses the O-buffer")
check(array_domain.IsInDomain(obuffer.SMProxy, 0) == 1, "InputArrayDomain refuses the O-buffer")
check(array_domain.IsInDomain(passed.SMProxy, 0) == 1,
      "InputArrayDomain refuses the O-buffer after Calculator + Pass Arrays")
check(array_domain.IsInDomain(ply.SMProxy, 0) == 0,
      "InputArrayDomain accepts the bare point cloud, which has no point arrays")
print("(d) Calculator + Pass Arrays + O-Buffer To Points: %d points, %d vertices"
      % (points_info.GetNumberOfPoints(), points_info.GetNumberOfCells()), flush=True)

# Writer and reader, found by the factories from the extension .obuf.
obuf_file = os.path.join(args.temp_dir, "ParaViewOBufferBunny.obuf")
if os.path.exists(obuf_file):
    os.remove(obuf_file)
writer = CreateWriter(obuf_file, obuffer)
check(writer is not None and writer.GetXMLName() == "OBufferWriter",
      "the writer factory picked %s for .obuf" % (writer and writer.GetXMLName()))
writer.CompressionLevel = 9
writer.UpdatePipeline()
check(os.path.isfile(obuf_file) and os.path.getsize(obuf_file) > 0, "the writer wrote nothing")
reader = OpenDataFile(obuf_file)
check(reader is not None and reader.GetXMLName() == "OBufferReader",
      "the reader factory picked %s for .obuf" % (reader and reader.GetXMLName()))
reader.UpdatePipeline()
reader_info = reader.GetDataInformation()
check(reader_info.GetNumberOfPoints() == 40256,
      "the .obuf file reads back %d samples" % reader_info.GetNumberOfPoints())
check(max(abs(a - b) for a, b in zip(reader_info.GetBounds(), obuffer_bounds)) == 0.0,
      "the .obuf file reads back other bounds: %s" % (reader_info.GetBounds(),))
for error in take_errors():
    check(False, "writer/reader: " + error)
print("(d) .obuf written (%d bytes) and read back by the factories' proxies"
      % os.path.getsize(obuf_file), flush=True)

# ---------------------------------------------------------------------------------------------
# (e) Rendering, compared with the baselines.


def compare(view, name):
    image = os.path.join(args.temp_dir, name)
    SaveScreenshot(image, view, ImageResolution=[400, 400])
    passed, error = compare_with_baseline(image, name, args)
    print("(e) %s compared with the baseline: error %g, threshold %g: %s"
          % (name, error, args.threshold, "passed" if passed else "FAILED"), flush=True)


def render_view():
    view = CreateView("RenderView")
    view.ViewSize = [400, 400]
    view.OrientationAxesVisibility = 0
    view.Background = [0.32, 0.34, 0.43]
    view.UseColorPaletteForBackground = 0
    return view


view = render_view()
display = Show(obuffer, view)
# The default is O-Buffer Splats (TestOBufferSplatsRepresentation.py draws that); this baseline
# is of Point Gaussian, which also draws the samples.
check(display.Representation == "O-Buffer Splats",
      "the O-buffer's default representation is %s, expected O-Buffer Splats (plugin.xml hint)"
      % display.Representation)
display.SetRepresentationType("Point Gaussian")
view.ResetCamera()
Render(view)
compare(view, "ParaViewMeshToOBuffer.png")

view = render_view()
display = Show(points, view)
display.SetRepresentationType("Points")
display.PointSize = 2.0
ColorBy(display, ("POINTS", "Height"))
display.RescaleTransferFunctionToDataRange(True, False)
view.ResetCamera()
Render(view)
compare(view, "ParaViewOBufferToPoints.png")

for error in take_errors():
    check(False, "rendering: " + error)

# ---------------------------------------------------------------------------------------------
# (f) Volume To O-Buffer on a real CT (headsq, 64 x 64 x 93) and on a real range grid (the
# Range Grid PLY Reader's image of bun000.ply, a depth image without camera).
VolumeToOBuffer = globals()["VolumeToOBuffer"]
RangeGridPLYReader = globals()["RangeGridPLYReader"]
ct = OpenDataFile(os.path.join(args.data, "ct", "headsq", "headsq.mhd"))
ct.UpdatePipeline()
voxels = ct.GetDataInformation().GetNumberOfPoints()
check(voxels == 64 * 64 * 93, "the CT has %d voxels, expected %d" % (voxels, 64 * 64 * 93))
volume = VolumeToOBuffer(registrationName="headsq.obuffer", Input=ct)
volume.UpdatePipeline()
for error in take_errors():
    check(False, "Volume To O-Buffer: " + error)
volume_info = volume.GetDataInformation()
check(volume_info.GetNumberOfPoints() == voxels,
      "Volume To O-Buffer keeps %d samples of %d voxels (no range set: all)"
      % (volume_info.GetNumberOfPoints(), voxels))
ct_bounds, ob_bounds = ct.GetDataInformation().GetBounds(), volume_info.GetBounds()
# Zero offsets quantized with 8 bits decode 2^-9 cells high (vtkImageDataToOBuffer.h): the
# bounds move by exactly that, up to rounding.
spacing = (3.2, 3.2, 3.2, 3.2, 1.5, 1.5)
check(all(abs(a - b) <= h / 512 * (1 + 1e-9) for a, b, h in zip(ct_bounds, ob_bounds, spacing)),
      "the volume O-buffer's bounds %s differ from the CT's %s" % (ob_bounds, ct_bounds))
check(volume_info.GetPointDataInformation().GetArrayInformation("GradientMagnitude") is not None,
      "Volume To O-Buffer gives no GradientMagnitude array")
grid = RangeGridPLYReader(registrationName="bun000.grid", FileName=ply_file)
grid.UpdatePipeline()
depth = VolumeToOBuffer(registrationName="bun000.depth.obuffer", Input=grid)
depth.Resolution = 128
depth.UpdatePipeline()
for error in take_errors():
    check(False, "Volume To O-Buffer on a range grid: " + error)
depth_info = depth.GetDataInformation()
# A surface at 128 cells along the bunny's longest side: thousands of cells, far fewer than the
# scan's 40256 points, and inside the scan's bounds (a cell's half diagonal of slack).
slack = 0.87 * max(ply_bounds[1] - ply_bounds[0], ply_bounds[3] - ply_bounds[2],
                   ply_bounds[5] - ply_bounds[4]) / 128
check(2000 < depth_info.GetNumberOfPoints() < 40256,
      "the range grid gives %d samples at resolution 128" % depth_info.GetNumberOfPoints())
db = depth_info.GetBounds()
check(all(db[2 * a] >= ply_bounds[2 * a] - slack and db[2 * a + 1] <= ply_bounds[2 * a + 1] + slack
          for a in range(3)),
      "the range-grid O-buffer's bounds %s leave the scan's %s" % (db, ply_bounds))
print("(f) Volume To O-Buffer: %d CT samples, %d range-grid samples"
      % (volume_info.GetNumberOfPoints(), depth_info.GetNumberOfPoints()), flush=True)

finish()
