#!/usr/bin/python3
"""A VTK Python pipeline: PLY reader -> vtkPolyDataToOBuffer -> vtkOBufferWriter ->
vtkOBufferReader, checking counts, attributes and the quantization error bound."""
import math
import os
import sys
import tempfile
import unittest

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy, numpy_to_vtk
from vtkmodules.vtkIOPLY import vtkPLYReader

from obuffer import (vtkOBuffer, vtkOBufferReader, vtkOBufferToPolyData, vtkOBufferWriter,
                     vtkPolyDataToOBuffer)

DATA = os.environ.get("OBUFFER_DATA_DIR", os.path.join(os.path.dirname(__file__), "..", "Data"))


def read_scan():
    reader = vtkPLYReader()
    reader.SetFileName(os.path.join(DATA, "bunny_scans", "bun000.ply"))
    reader.Update()
    pd = reader.GetOutput()
    xyz = vtk_to_numpy(pd.GetPoints().GetData()).astype(np.float64)
    # Attributes to follow through the files: the distance from the centroid, and the input id.
    dist = numpy_to_vtk(np.linalg.norm(xyz - xyz.mean(0), axis=1).astype(np.float32), deep=1)
    dist.SetName("Distance")
    ids = numpy_to_vtk(np.arange(len(xyz), dtype=np.int64), deep=1)
    ids.SetName("InputId")
    pd.GetPointData().SetScalars(dist)
    pd.GetPointData().AddArray(ids)
    return pd, xyz


class PointCloudPipeline(unittest.TestCase):
    def test_reader_to_obuffer_to_file_and_back(self):
        scan, xyz = read_scan()
        self.assertEqual(scan.GetNumberOfPoints(), 40256)
        for bits in (4, 8, 16):
            with self.subTest(bits=bits):
                convert = vtkPolyDataToOBuffer()
                convert.SetInputData(scan)
                convert.SetModeToNonuniform()
                convert.SetResolution(300)
                convert.SetBitsPerAxis(bits)
                with tempfile.TemporaryDirectory() as tmp:
                    path = os.path.join(tmp, "bunny.obuf")
                    writer = vtkOBufferWriter()
                    writer.SetInputConnection(convert.GetOutputPort())
                    writer.SetFileName(path)
                    self.assertEqual(writer.Write(), 1)
                    self.assertTrue(vtkOBufferReader.CanReadFile(path))
                    reader = vtkOBufferReader()
                    reader.SetFileName(path)
                    reader.Update()
                    ob = reader.GetOutput()
                self.assertIsInstance(ob, vtkOBuffer)
                self.assertEqual(ob.GetNumberOfSamples(), 40256)
                self.assertEqual(ob.GetBitsPerAxis(), bits)
                self.assertEqual(ob.GetDimension(), 3)
                self.assertEqual(ob.GetDimensions()[0], 300)

                # Attributes survive and keep their roles.
                self.assertEqual(ob.GetPointData().GetScalars().GetName(), "Distance")
                ids = vtk_to_numpy(ob.GetPointData().GetArray("InputId"))
                self.assertEqual(sorted(ids.tolist()), list(range(40256)))
                dist = vtk_to_numpy(ob.GetPointData().GetArray("Distance"))
                expected = np.linalg.norm(xyz - xyz.mean(0), axis=1).astype(np.float32)
                np.testing.assert_array_equal(dist, expected[ids])

                # Every sample within sqrt(3)/2 * 2^-bits grid units of its point, and the bound
                # is almost reached.
                to_points = vtkOBufferToPolyData()
                to_points.SetInputData(ob)
                to_points.Update()
                decoded = vtk_to_numpy(to_points.GetOutput().GetPoints().GetData())
                err = np.linalg.norm(decoded - xyz[ids], axis=1) / ob.GetSpacing()[0]
                bound = math.sqrt(3) / 2 * 2.0 ** -bits
                self.assertLessEqual(err.max(), bound * (1 + 1e-9))
                self.assertGreater(err.max(), 0.5 * bound)

    def test_corrupt_file_is_refused(self):
        scan, _ = read_scan()
        convert = vtkPolyDataToOBuffer()
        convert.SetInputData(scan)
        writer = vtkOBufferWriter()
        writer.SetInputConnection(convert.GetOutputPort())
        writer.SetWriteToOutputString(True)
        writer.Write()
        data = bytearray(writer.GetOutputString(), "latin-1") if isinstance(
            writer.GetOutputString(), str) else bytearray(writer.GetOutputString())
        self.assertGreater(len(data), 128)
        reader = vtkOBufferReader()
        reader.SetReadFromInputString(True)
        reader.GlobalWarningDisplayOff()
        truncated = bytes(data[: len(data) // 2])
        reader.SetInputString(truncated, len(truncated))
        reader.Update()
        self.assertEqual(reader.GetOutput().GetNumberOfSamples(), 0)
        self.assertIn("truncated", reader.GetLastError())
        reader.GlobalWarningDisplayOn()


if __name__ == "__main__":
    unittest.main(verbosity=2)
