#!/usr/bin/python3
"""vtkMergeOBuffers from Python: an O-buffer point cloud, a plain point cloud and a sphere mesh
(both converted on the way) on one repeatable input port; positions checked against numpy
within the quantization bound, source ids and names, the overlap rules, and RemoveAllInputs."""
import math
import unittest

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy, numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkCommand, vtkPoints, vtkStringArray
from vtkmodules.vtkCommonDataModel import vtkPolyData
from vtkmodules.vtkFiltersCore import vtkTriangleFilter
from vtkmodules.vtkFiltersSources import vtkSphereSource
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING

from obuffer import vtkMergeOBuffers, vtkOBuffer, vtkPolyDataToOBuffer

BITS = 8


def cloud(xyz, name=None):
    """A plain point cloud carrying its point index as "PointId"."""
    pd = vtkPolyData()
    points = vtkPoints()
    points.SetDataTypeToDouble()
    points.SetData(numpy_to_vtk(np.ascontiguousarray(xyz), deep=1))
    pd.SetPoints(points)
    ids = numpy_to_vtk(np.arange(len(xyz), dtype=np.int32), deep=1)
    ids.SetName("PointId")
    pd.GetPointData().AddArray(ids)
    if name:
        names = vtkStringArray()
        names.SetName("Name")
        names.InsertNextValue(name)
        pd.GetFieldData().AddArray(names)
    return pd


def samples(ob):
    """Decoded positions, SourceId and PointId of an O-buffer as numpy arrays."""
    xyz = np.array([ob.GetPoint(i) for i in range(ob.GetNumberOfPoints())]).reshape(-1, 3)
    pd = ob.GetPointData()
    return (xyz, vtk_to_numpy(pd.GetArray("SourceId")), vtk_to_numpy(pd.GetArray("PointId")))


class Errors:
    """The text of every error of an algorithm and of its executive."""

    def __init__(self, obj):
        self.messages = []

        @calldata_type(VTK_STRING)
        def record(caller, event, message):
            self.messages.append(message)

        obj.AddObserver(vtkCommand.ErrorEvent, record)
        obj.GetExecutive().AddObserver(vtkCommand.ErrorEvent, record)


class MergeOBuffers(unittest.TestCase):
    def setUp(self):
        rng = np.random.default_rng(20240611)
        self.xyz_a = rng.uniform(0.0, 1.0, (4000, 3))
        self.xyz_b = rng.uniform(0.3, 1.4, (3000, 3))
        self.convert = vtkPolyDataToOBuffer()
        self.convert.SetInputData(cloud(self.xyz_a))
        self.convert.SetModeToNonuniform()
        self.convert.SetSpacing(0.04, 0.04, 0.04)
        self.convert.SetBitsPerAxis(BITS)
        self.sphere = vtkSphereSource()
        self.sphere.SetCenter(0.5, 0.5, 0.5)
        self.sphere.SetRadius(0.35)
        self.sphere.SetThetaResolution(40)
        self.sphere.SetPhiResolution(40)
        self.triangles = vtkTriangleFilter()
        self.triangles.SetInputConnection(self.sphere.GetOutputPort())

    def merge(self, rule=vtkMergeOBuffers.KEEP_ALL):
        merge = vtkMergeOBuffers()
        merge.AddInputConnection(self.convert.GetOutputPort())
        merge.AddInputData(cloud(self.xyz_b, "scan B"))  # plain: its field data names it
        merge.AddInputConnection(self.triangles.GetOutputPort())
        merge.SetConversionModeToNonuniform()
        merge.SetCellRule(rule)
        return merge

    def test_keep_all_places_every_sample_within_the_bound(self):
        merge = self.merge()
        merge.Update()
        out = merge.GetOutput()
        self.assertIsInstance(out, vtkOBuffer)
        self.assertEqual(merge.GetNumberOfSources(), 3)
        names = out.GetFieldData().GetAbstractArray("SourceNames")
        self.assertEqual([names.GetValue(i) for i in range(3)], ["Source 0", "scan B", "Source 2"])
        # The output grid is the O-buffer input's (the only one): spacing 0.04, 8 bits.
        self.assertEqual(tuple(out.GetSpacing()), (0.04, 0.04, 0.04))
        self.assertEqual(out.GetBitsPerAxis(), BITS)
        xyz, source, point = samples(out)
        counts = np.bincount(source, minlength=3)
        self.assertEqual(counts[0], 4000)  # nonuniform: every point
        self.assertEqual(counts[1], 3000)
        self.assertGreater(counts[2], 500)  # the sphere's surface samples
        bound = 0.04 * 0.5 / 2 ** BITS + 1e-12
        # Source 0 re-quantizes on its own grid (input A's cells, moved by whole cells): within
        # the quantization bound of the input points; source 1 too, as a plain cloud.
        for s, ref in ((0, self.xyz_a), (1, self.xyz_b)):
            mine = source == s
            err = np.abs(xyz[mine] - ref[point[mine]]).max(axis=0)
            self.assertTrue(np.all(err <= bound), (s, err, bound))
        radius = np.linalg.norm(xyz[source == 2] - 0.5, axis=1)
        self.assertLess(np.abs(radius - 0.35).max(), 0.003)
        normals = vtk_to_numpy(out.GetPointData().GetNormals())
        self.assertTrue(np.allclose(np.linalg.norm(normals[source == 2], axis=1), 1.0, atol=1e-5))
        self.assertTrue(np.all(np.isnan(normals[source != 2])))

    def test_rules_remove_overlaps_between_inputs(self):
        merge = self.merge()
        merge.Update()
        total = merge.GetOutput().GetNumberOfPoints()
        nearest = self.merge(vtkMergeOBuffers.KEEP_NEAREST)
        nearest.Update()
        removed = nearest.GetNumberOfRemovedSamples()
        self.assertGreater(removed, 100)
        self.assertEqual(nearest.GetOutput().GetNumberOfPoints(), total - removed)
        # The cloud A above everything: its samples all survive, and nothing of the others
        # survives in a cell that A occupies.
        priority = self.merge(vtkMergeOBuffers.KEEP_BY_PRIORITY)
        priority.SetInputPriority(0, 10.0)
        self.assertEqual(priority.GetInputPriority(0), 10.0)
        self.assertEqual(priority.GetInputPriority(2), 2.0)  # unset: its index
        priority.Update()
        out = priority.GetOutput()
        _, source, _ = samples(out)
        self.assertEqual(int((source == 0).sum()), 4000)
        cells = {}
        for i in range(out.GetNumberOfPoints()):
            ijk = [0, 0, 0]
            out.GetSampleGridPoint(i, ijk)
            cells.setdefault(tuple(ijk), set()).add(int(source[i]))
        self.assertTrue(all(len(c) == 1 for c in cells.values() if 0 in c))

    def test_remove_all_inputs_and_bad_input(self):
        merge = self.merge()
        merge.RemoveAllInputs()
        errors = Errors(merge)
        merge.Update()
        self.assertTrue(any("No input" in m for m in errors.messages), errors.messages)
        self.assertEqual(merge.GetOutput().GetNumberOfPoints(), 0)
        bad = self.xyz_b.copy()
        bad[5, 1] = math.nan
        merge.AddInputData(cloud(bad))
        merge.Update()
        self.assertTrue(any("point 5" in m for m in errors.messages), errors.messages)
        self.assertEqual(merge.GetOutput().GetNumberOfPoints(), 0)


if __name__ == "__main__":
    unittest.main()
