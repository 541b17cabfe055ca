#!/usr/bin/python3
"""vtkCoarsenOBuffer from Python (a hierarchical O-buffer, paper section 5): a sphere mesh
converted at 128 cells and coarsened by one and two levels in a pipeline; the coarse samples
checked with numpy against the true sphere, the counts against the surface's area scaling, and
a merge of the sphere with a point cloud keeps its two sources apart with their names (and the
fine-to-coarse map says so)."""
import unittest

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy, numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkCommand, vtkPoints
from vtkmodules.vtkCommonDataModel import vtkPolyData
from vtkmodules.vtkFiltersCore import vtkTriangleFilter
from vtkmodules.vtkFiltersSources import vtkSphereSource

from obuffer import vtkCoarsenOBuffer, vtkMergeOBuffers, vtkOBufferToPolyData, vtkPolyDataToOBuffer

RADIUS = 1.0


def sphere_obuffer(resolution):
    sphere = vtkSphereSource()
    sphere.SetRadius(RADIUS)
    sphere.SetThetaResolution(160)
    sphere.SetPhiResolution(160)
    triangles = vtkTriangleFilter()
    triangles.SetInputConnection(sphere.GetOutputPort())
    convert = vtkPolyDataToOBuffer()
    convert.SetInputConnection(triangles.GetOutputPort())
    convert.SetResolution(resolution)
    convert.SetBitsPerAxis(8)
    return convert


def positions(algorithm):
    decode = vtkOBufferToPolyData()
    decode.SetInputConnection(algorithm.GetOutputPort())
    decode.Update()
    return vtk_to_numpy(decode.GetOutput().GetPoints().GetData())


class CoarsenOBufferTest(unittest.TestCase):
    def test_sphere_levels(self):
        fine = sphere_obuffer(128)
        fine.Update()
        n0 = fine.GetOutput().GetNumberOfSamples()
        h0 = fine.GetOutput().GetSpacing()[0]
        previous = n0
        for levels in (1, 2):
            coarsen = vtkCoarsenOBuffer()
            coarsen.SetInputConnection(fine.GetOutputPort())
            coarsen.SetLevels(levels)
            coarsen.Update()
            out = coarsen.GetOutput()
            h = out.GetSpacing()[0]
            self.assertAlmostEqual(h, h0 * 2 ** levels, delta=1e-12 * h)
            n = out.GetNumberOfSamples()
            # A surface: about a quarter of the samples per level (staircase cells vary it).
            self.assertGreater(n, 0.15 * previous)
            self.assertLess(n, 0.4 * previous)
            previous = n
            r = np.linalg.norm(positions(coarsen), axis=1)
            error = np.abs(r - RADIUS) / h  # coarse cells
            self.assertLess(error.max(), 0.2, "levels %d" % levels)
            self.assertLess(error.mean(), 0.02, "levels %d" % levels)
            normals = vtk_to_numpy(out.GetPointData().GetNormals())
            self.assertLess(np.abs(np.linalg.norm(normals, axis=1) - 1.0).max(), 1e-3)

    def test_merged_sources_stay_apart(self):
        fine = sphere_obuffer(64)
        # A plain point cloud on the same sphere: in the merge, its points share cells with
        # the mesh's samples but are another source.
        rng = np.random.default_rng(7)
        xyz = rng.normal(size=(3000, 3))
        xyz = RADIUS * xyz / np.linalg.norm(xyz, axis=1)[:, None]
        cloud = vtkPolyData()
        points = vtkPoints()
        points.SetDataTypeToDouble()
        points.SetData(numpy_to_vtk(np.ascontiguousarray(xyz), deep=1))
        cloud.SetPoints(points)
        merge = vtkMergeOBuffers()
        merge.AddInputConnection(fine.GetOutputPort())
        merge.AddInputData(cloud)
        merge.SetInputName(0, "mesh")
        merge.SetInputName(1, "cloud")
        coarsen = vtkCoarsenOBuffer()
        coarsen.SetInputConnection(merge.GetOutputPort())
        coarsen.GenerateFineToCoarseMapOn()
        errors = []
        coarsen.AddObserver(vtkCommand.ErrorEvent, lambda *args: errors.append(args))
        coarsen.Update()
        self.assertEqual(errors, [])
        out = coarsen.GetOutput()
        source = vtk_to_numpy(out.GetPointData().GetArray("SourceId"))
        self.assertEqual(sorted(set(source.tolist())), [0, 1])
        # The map sends each merged sample to a coarse sample of its own source, and every
        # coarse sample gets some.
        to = vtk_to_numpy(coarsen.GetFineToCoarseMap())
        fine_source = vtk_to_numpy(merge.GetOutput().GetPointData().GetArray("SourceId"))
        self.assertEqual(len(to), merge.GetOutput().GetNumberOfSamples())
        np.testing.assert_array_equal(source[to], fine_source)
        self.assertEqual(len(np.unique(to)), out.GetNumberOfSamples())
        # The cloud has no normals (the merge gives it NaN): its coarse samples keep NaN, the
        # mesh's get unit normals.
        normals = vtk_to_numpy(out.GetPointData().GetNormals())
        self.assertTrue(np.isnan(normals[source == 1]).all())
        self.assertLess(np.abs(np.linalg.norm(normals[source == 0], axis=1) - 1.0).max(), 1e-3)
        names = out.GetFieldData().GetAbstractArray("SourceNames")
        self.assertIsNotNone(names)
        self.assertEqual([names.GetValue(i) for i in range(names.GetNumberOfValues())],
                         ["mesh", "cloud"])
        # Each source on its own is what coarsening it alone gives: as many samples.
        alone = vtkCoarsenOBuffer()
        alone.SetInputConnection(merge.GetOutputPort())
        alone.SetSourceArrayName("")  # one source: the two share their cells
        alone.Update()
        self.assertLess(alone.GetOutput().GetNumberOfSamples(), out.GetNumberOfSamples())

    def test_not_an_obuffer(self):
        coarsen = vtkCoarsenOBuffer()
        cloud = vtkPolyData()
        points = vtkPoints()
        points.InsertNextPoint(0.0, 0.0, 0.0)
        cloud.SetPoints(points)
        coarsen.SetInputData(cloud)
        errors = []
        coarsen.AddObserver(vtkCommand.ErrorEvent, lambda *args: errors.append(args))
        coarsen.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *args: None)
        coarsen.Update()
        self.assertEqual(len(errors), 1)
        self.assertEqual(coarsen.GetOutput().GetNumberOfSamples(), 0)


if __name__ == "__main__":
    unittest.main()
