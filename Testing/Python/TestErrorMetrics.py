#!/usr/bin/python3
"""vtkOBufferErrorMetrics from Python: points at known heights above an oblique plane mesh ->
vtkPolyDataToOBuffer -> error metrics, checked against numpy (exact plane distances of the
decoded positions, brute-force nearest samples) and against the analytic heights within the
quantization bound."""
import math
import unittest

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy, numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkCommand, vtkPoints
from vtkmodules.vtkCommonDataModel import vtkPolyData
from vtkmodules.vtkCommonTransforms import vtkTransform
from vtkmodules.vtkFiltersGeneral import vtkTransformPolyDataFilter
from vtkmodules.vtkFiltersSources import vtkPlaneSource

from obuffer import vtkOBufferErrorMetrics, vtkPolyDataToOBuffer

SPACING = 0.05
BITS = 16


def oblique_plane():
    """The quads of a 4 x 3 plane, rotated and moved; returns the filter and (origin, normal)."""
    plane = vtkPlaneSource()
    plane.SetOrigin(0, 0, 0)
    plane.SetPoint1(4, 0, 0)
    plane.SetPoint2(0, 3, 0)
    plane.SetResolution(4, 3)
    transform = vtkTransform()
    transform.Translate(1.0, -0.5, 0.25)
    transform.RotateWXYZ(50.0, 0.3, -1.0, 2.0)
    move = vtkTransformPolyDataFilter()
    move.SetInputConnection(plane.GetOutputPort())
    move.SetTransform(transform)
    move.SetOutputPointsPrecision(1)  # double
    o = np.array(transform.TransformPoint(0, 0, 0))
    ex = np.array(transform.TransformPoint(1, 0, 0)) - o
    ey = np.array(transform.TransformPoint(0, 1, 0)) - o
    n = np.cross(ex, ey)
    return move, transform, o, n / np.linalg.norm(n)


def point_cloud(xyz):
    points = vtkPoints()
    points.SetData(numpy_to_vtk(np.ascontiguousarray(xyz), deep=1))
    pd = vtkPolyData()
    pd.SetPoints(points)
    return pd


class ErrorMetrics(unittest.TestCase):
    def setUp(self):
        self.mesh, transform, self.origin, self.normal = oblique_plane()
        rng = np.random.default_rng(2024)
        count = 600
        st = np.column_stack([rng.uniform(0.5, 3.5, count), rng.uniform(0.5, 2.5, count)])
        # Heights up to 0.3: less than the 0.5 margin to the plane's edges, so the nearest
        # point of the mesh is the foot of the perpendicular.
        self.height = rng.uniform(-0.3, 0.3, count)
        feet = np.array([transform.TransformPoint(s, t, 0.0) for s, t in st])
        self.xyz = feet + self.height[:, None] * self.normal
        ids = numpy_to_vtk(np.arange(count, dtype=np.int64), deep=1)
        ids.SetName("InputId")
        self.cloud = point_cloud(self.xyz)
        self.cloud.GetPointData().AddArray(ids)

    def measure(self, density=16.0):
        convert = vtkPolyDataToOBuffer()
        convert.SetInputData(self.cloud)
        convert.SetModeToNonuniform()
        convert.SetSpacing(SPACING, SPACING, SPACING)
        convert.SetBitsPerAxis(BITS)
        metrics = vtkOBufferErrorMetrics()
        metrics.SetInputConnection(convert.GetOutputPort())
        metrics.SetMeshConnection(self.mesh.GetOutputPort())
        metrics.SetMeshSamplesPerCellArea(density)
        metrics.Update()
        return metrics

    def test_sample_to_mesh_matches_numpy(self):
        metrics = self.measure()
        out = metrics.GetOutput()
        self.assertEqual(out.GetNumberOfPoints(), len(self.xyz))
        self.assertEqual(out.GetNumberOfVerts(), len(self.xyz))
        self.assertAlmostEqual(metrics.GetGridUnit(), SPACING, delta=1e-15)
        decoded = vtk_to_numpy(out.GetPoints().GetData())
        ids = vtk_to_numpy(out.GetPointData().GetArray("InputId"))
        distance = vtk_to_numpy(out.GetPointData().GetArray("SampleToMeshDistance"))
        # numpy: distance of each decoded position to the plane, grid units (exact in double).
        expected = np.abs((decoded - self.origin) @ self.normal) / SPACING
        np.testing.assert_allclose(distance, expected, rtol=0, atol=1e-9)
        self.assertAlmostEqual(metrics.GetSampleToMeshMean(), expected.mean(), delta=1e-9)
        self.assertAlmostEqual(metrics.GetSampleToMeshRms(), math.sqrt((expected ** 2).mean()),
                               delta=1e-9)
        self.assertAlmostEqual(metrics.GetSampleToMeshMax(), expected.max(), delta=1e-9)
        # Against the heights the points were made with: within the quantization bound.
        bound = math.sqrt(3) / 2 * 2.0 ** -BITS + 1e-9
        analytic = np.abs(self.height[ids]) / SPACING
        self.assertLessEqual(np.abs(distance - analytic).max(), bound)
        self.assertGreater(metrics.GetSampleToMeshMax(), 5.5)  # heights reach 0.3 / 0.05 = 6
        # The field arrays hold the same numbers.
        fd = out.GetFieldData()
        s2m = [fd.GetArray("SampleToMeshError").GetComponent(0, c) for c in range(3)]
        m2s = [fd.GetArray("MeshToSampleError").GetComponent(0, c) for c in range(3)]
        self.assertEqual(s2m, [metrics.GetSampleToMeshMean(), metrics.GetSampleToMeshRms(),
                               metrics.GetSampleToMeshMax()])
        self.assertEqual(m2s, [metrics.GetMeshToSampleMean(), metrics.GetMeshToSampleRms(),
                               metrics.GetMeshToSampleMax()])

    def test_mesh_to_sample_is_bracketed_by_numpy(self):
        metrics = self.measure()
        decoded = vtk_to_numpy(metrics.GetOutput().GetPoints().GetData())
        mesh = self.mesh.GetOutput()
        vertices = vtk_to_numpy(mesh.GetPoints().GetData())

        def nearest(points):
            d = np.sqrt(((points[:, None, :] - decoded[None, :, :]) ** 2).sum(-1))
            return d.min(1) / SPACING

        # The mesh's vertices are mesh samples: the maximum is at least theirs.
        self.assertGreaterEqual(metrics.GetMeshToSampleMax(), nearest(vertices).max() - 1e-12)
        # ... and at most the supremum over the surface: the centres of a fine grid of squares
        # on it (side 0.02 in plane coordinates) plus half a square's diagonal.
        _, transform, _, _ = oblique_plane()
        step = 0.02
        s, t = np.meshgrid(np.arange(step / 2, 4, step), np.arange(step / 2, 3, step))
        fine = np.array([transform.TransformPoint(a, b, 0.0) for a, b in zip(s.ravel(), t.ravel())])
        supremum = max(nearest(chunk).max() for chunk in np.array_split(fine, 60))
        self.assertLessEqual(metrics.GetMeshToSampleMax(),
                             supremum + step * math.sqrt(0.5) / SPACING + 1e-9)
        # The mean and the RMS of the documented quasi-uniform sampling are close to the area
        # mean and RMS, here by the midpoint rule on the fine grid (stated tolerance: 0.5 %).
        fine_distance = np.concatenate([nearest(chunk) for chunk in np.array_split(fine, 60)])
        self.assertAlmostEqual(metrics.GetMeshToSampleMean(), fine_distance.mean(),
                               delta=0.005 * fine_distance.mean())
        self.assertAlmostEqual(metrics.GetMeshToSampleRms(), math.sqrt((fine_distance ** 2).mean()),
                               delta=0.005 * math.sqrt((fine_distance ** 2).mean()))
        # 600 samples on 12 world units^2 = 4800 cells: far apart, so a hole by the definition.
        self.assertTrue(metrics.GetHasHole())
        self.assertGreater(metrics.GetNumberOfMeshSamples(),
                           mesh.GetNumberOfPoints() + 2 * mesh.GetNumberOfPolys())

    def test_bad_input_is_an_error(self):
        errors = []
        metrics = vtkOBufferErrorMetrics()
        metrics.AddObserver(vtkCommand.ErrorEvent, lambda *args: errors.append(args))
        metrics.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *args: errors.append(args))
        metrics.SetInputData(self.cloud)  # a point cloud, not an O-buffer
        metrics.SetMeshConnection(self.mesh.GetOutputPort())
        metrics.Update()
        self.assertGreater(len(errors), 0)
        self.assertEqual(metrics.GetOutput().GetNumberOfPoints(), 0)
        self.assertEqual(metrics.GetSampleToMeshMax(), 0.0)
        self.assertEqual(metrics.GetNumberOfMeshSamples(), 0)


if __name__ == "__main__":
    unittest.main(verbosity=2)
