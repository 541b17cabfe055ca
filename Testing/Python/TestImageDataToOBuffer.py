#!/usr/bin/python3
"""vtkImageDataToOBuffer and vtkRangeGridPLYReader from Python, checked with numpy: the tooth CT
(vtkMetaImageReader) with an opacity function and a scalar range against a numpy selection,
positions, values and the documented gradient rule; the bun000 range grid against a numpy
parse of the PLY file; a depth-image pipeline; and an error case."""
import math
import os
import unittest

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
from vtkmodules.vtkIOImage import vtkMetaImageReader

from obuffer import vtkImageDataToOBuffer, vtkOBuffer, vtkRangeGridPLYReader

DATA = os.environ.get("OBUFFER_DATA_DIR", os.path.join(os.path.dirname(__file__), "..", "Data"))


def read_tooth():
    reader = vtkMetaImageReader()
    reader.SetFileName(os.path.join(DATA, "ct", "tooth_103x94x161_uint8.mhd"))
    reader.Update()
    image = reader.GetOutput()
    nx, ny, nz = image.GetDimensions()
    voxels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(nz, ny, nx)
    return image, voxels


def parse_range_grid(path):
    """An independent parse of a binary Stanford range scan: vertices and the grid's indices."""
    with open(path, "rb") as f:
        data = f.read()
    start = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:start].decode()
    n = int(header.split("element vertex ")[1].split()[0])
    cols = int(header.split("num_cols ")[1].split()[0])
    rows = int(header.split("num_rows ")[1].split()[0])
    xyz = np.frombuffer(data, dtype="<f4", count=3 * n, offset=start).reshape(-1, 3)
    pos = start + 12 * n
    cell = np.full(cols * rows, -1, dtype=np.int64)
    for c in range(cols * rows):
        k = data[pos]
        if k:
            cell[c] = int(np.frombuffer(data, dtype="<i4", count=1, offset=pos + 1)[0])
        pos += 1 + 4 * k
    return xyz, cell, cols, rows


class ImageDataToOBuffer(unittest.TestCase):
    def test_tooth_selection_positions_values_normals(self):
        image, voxels = read_tooth()
        opacity = vtkPiecewiseFunction()
        opacity.AddPoint(80.0, 0.0)
        opacity.AddPoint(200.0, 1.0)
        convert = vtkImageDataToOBuffer()
        convert.SetInputData(image)
        convert.SetOpacityFunction(opacity)
        convert.SetScalarRange(0.0, 230.0)
        convert.Update()
        ob = convert.GetOutput()
        self.assertIsInstance(ob, vtkOBuffer)
        # The numpy selection: opacity > 0 (values above 80, the ramp is linear) and <= 230.
        keep = (voxels > 80) & (voxels <= 230)
        self.assertEqual(ob.GetNumberOfSamples(), int(keep.sum()))
        self.assertEqual(convert.GetNumberOfKeptSamples(), int(keep.sum()))
        self.assertEqual(convert.GetNumberOfVoxels(), voxels.size)
        # Positions: on the voxels (spacing 1, origin 0) within 2^-9 per axis.
        xyz = vtk_to_numpy(ob.GetPoints().GetData()).astype(np.float64)
        ijk = np.rint(xyz).astype(np.int64)
        self.assertLessEqual(np.abs(xyz - ijk).max(), 2.0 ** -9 + 1e-12)
        i, j, k = ijk[:, 0], ijk[:, 1], ijk[:, 2]
        self.assertTrue(keep[k, j, i].all())
        self.assertEqual(len(np.unique(i + 103 * (j + 94 * k))), len(i))
        scalars = vtk_to_numpy(ob.GetPointData().GetArray("MetaImage"))
        np.testing.assert_array_equal(scalars, voxels[k, j, i])
        # Normals: -g/|g|, g by central differences with the boundary voxel replicated.
        padded = np.pad(voxels.astype(np.float64), 1, mode="edge")
        z, y, x = k + 1, j + 1, i + 1
        g = np.stack([(padded[z, y, x + 1] - padded[z, y, x - 1]) / 2,
                      (padded[z, y + 1, x] - padded[z, y - 1, x]) / 2,
                      (padded[z + 1, y, x] - padded[z - 1, y, x]) / 2], axis=1)
        length = np.linalg.norm(g, axis=1)
        normals = vtk_to_numpy(ob.GetPointData().GetArray("Normals"))
        magnitude = vtk_to_numpy(ob.GetPointData().GetArray("GradientMagnitude"))
        np.testing.assert_allclose(magnitude, length, rtol=1e-6, atol=1e-6)
        expected = np.divide(-g, length[:, None], out=np.zeros_like(g), where=length[:, None] > 0)
        np.testing.assert_allclose(normals, expected, rtol=0, atol=2e-6)

    def test_range_grid_reader_and_depth_image(self):
        path = os.path.join(DATA, "bunny_scans", "bun000.ply")
        xyz, cell, cols, rows = parse_range_grid(path)
        reader = vtkRangeGridPLYReader()
        reader.SetFileName(path)
        reader.Update()
        image = reader.GetOutput()
        self.assertEqual(image.GetDimensions(), (cols, rows, 1))
        points = vtk_to_numpy(image.GetPointData().GetArray("Points"))
        valid = vtk_to_numpy(image.GetPointData().GetArray("Valid"))
        np.testing.assert_array_equal(valid, (cell >= 0).astype(np.uint8))
        np.testing.assert_array_equal(points[cell >= 0], xyz[cell[cell >= 0]])
        self.assertTrue(np.isnan(points[cell < 0]).all())
        self.assertEqual(reader.GetNumberOfValidPixels(), len(xyz))

        convert = vtkImageDataToOBuffer()
        convert.SetInputConnection(reader.GetOutputPort())
        convert.SetResolution(200)
        convert.Update()
        ob = convert.GetOutput()
        self.assertGreater(ob.GetNumberOfSamples(), 20000)
        self.assertGreater(convert.GetNumberOfTriangles(), 70000)
        self.assertEqual(ob.GetDimensions()[0], 200)
        # Every sample near a scan point (no triangle across a jump): within the reach of a
        # triangle of edges up to 5 footprints (about 1 mm), checked by brute force on a subset.
        samples = vtk_to_numpy(ob.GetPoints().GetData()).astype(np.float64)[::50]
        nearest = np.array([np.sqrt(((xyz - s) ** 2).sum(1)).min() for s in samples])
        self.assertLess(nearest.max(), 5 * math.hypot(0.00056, 0.00082) / math.sqrt(3) + 0.001)

    def test_bad_input_is_an_error(self):
        errors = []
        convert = vtkImageDataToOBuffer()
        convert.AddObserver(vtkCommand.ErrorEvent, lambda *args: errors.append(args))
        convert.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *args: errors.append(args))
        image = vtkImageData()
        image.SetExtent(0, 4, 0, 4, 0, 4)
        image.SetSpacing(1.0, 0.0, 1.0)
        image.AllocateScalars(10, 1)  # VTK_FLOAT
        convert.SetInputData(image)
        convert.Update()
        self.assertGreater(len(errors), 0)
        self.assertEqual(convert.GetOutput().GetNumberOfPoints(), 0)


if __name__ == "__main__":
    unittest.main(verbosity=2)
