#!/usr/bin/python3
"""Re-encode a VTK XML PolyData file with LZMA compression (level 9, appended raw data, 1 MiB
blocks) and check that nothing changed: the points bit for bit, every cell array
(connectivity and offsets), every point, cell and field array byte for byte.

Used for ct/cranium_ct0051_bone_surface.vtp (8.9 MB with zlib in the source, 5.4 MB here):
    reencode_vtp_lzma.py <source.vtp> <output.vtp>        re-encode, then verify
    reencode_vtp_lzma.py --verify <source.vtp> <copy.vtp> verify only
Run with VTK's Python (/usr/bin/python3 on Debian).
"""
import sys

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOCore import vtkLZMADataCompressor
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLPolyDataWriter


def read(path):
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def write(polydata, path):
    compressor = vtkLZMADataCompressor()
    compressor.SetCompressionLevel(9)
    writer = vtkXMLPolyDataWriter()
    writer.SetInputData(polydata)
    writer.SetFileName(path)
    writer.SetCompressor(compressor)
    writer.SetDataModeToAppended()
    writer.EncodeAppendedDataOff()
    writer.SetBlockSize(1 << 20)
    if not writer.Write():
        raise SystemExit("writing failed")


def same_bytes(x, y):
    return x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x.view(np.uint8), y.view(np.uint8))


def verify(a, b):
    assert a.GetNumberOfPoints() == b.GetNumberOfPoints(), "point count"
    assert same_bytes(vtk_to_numpy(a.GetPoints().GetData()), vtk_to_numpy(b.GetPoints().GetData())), "points"
    for kind in ("GetVerts", "GetLines", "GetPolys", "GetStrips"):
        ca, cb = getattr(a, kind)(), getattr(b, kind)()
        assert ca.GetNumberOfCells() == cb.GetNumberOfCells(), kind
        for part in ("GetConnectivityArray", "GetOffsetsArray"):
            assert same_bytes(vtk_to_numpy(getattr(ca, part)()), vtk_to_numpy(getattr(cb, part)())), kind
    for getter in ("GetPointData", "GetCellData", "GetFieldData"):
        da, db = getattr(a, getter)(), getattr(b, getter)()
        assert da.GetNumberOfArrays() == db.GetNumberOfArrays(), getter
        for i in range(da.GetNumberOfArrays()):
            x = da.GetArray(i)
            y = db.GetArray(x.GetName())
            assert y is not None and x.GetNumberOfComponents() == y.GetNumberOfComponents(), x.GetName()
            assert same_bytes(vtk_to_numpy(x), vtk_to_numpy(y)), getter + " " + x.GetName()
    return (a.GetNumberOfPoints(), a.GetNumberOfPolys(), a.GetNumberOfStrips(),
            [a.GetPointData().GetArrayName(i) for i in range(a.GetPointData().GetNumberOfArrays())],
            [a.GetFieldData().GetArrayName(i) for i in range(a.GetFieldData().GetNumberOfArrays())])


if __name__ == "__main__":
    verify_only = sys.argv[1] == "--verify"
    source, output = sys.argv[-2], sys.argv[-1]
    original = read(source)
    if not verify_only:
        write(original, output)
    points, polys, strips, point_arrays, field_arrays = verify(original, read(output))
    print(f"{output}: identical to {source}: {points} points, {polys} polygons, {strips} strips, "
          f"point arrays {point_arrays}, field arrays {field_arrays}")
