#!/usr/bin/python3
# Writes Testing/Data/obuf/spiral-version1.obuf with the version-1 writer (commit d56fb8e).
# Run from the repository root of that commit: PYTHONPATH=build/lib/python3/dist-packages python3 Testing/Data/obuf/make_spiral_version1.py
import math
from vtkmodules.vtkCommonCore import vtkPoints, vtkIntArray
from vtkmodules.vtkCommonDataModel import vtkPolyData
from obuffer import vtkPolyDataToOBuffer, vtkOBufferWriter
N = 500
pts = vtkPoints(); pts.SetDataTypeToDouble()
idx = vtkIntArray(); idx.SetName("Index")
for i in range(N):
    t = 0.37 * i; r = 1.0 + 0.3 * i / N
    pts.InsertNextPoint(r * math.cos(t), r * math.sin(t), 2.0 * i / N - 1.0)
    idx.InsertNextValue(i)
pd = vtkPolyData(); pd.SetPoints(pts); pd.GetPointData().AddArray(idx)
f = vtkPolyDataToOBuffer(); f.SetInputData(pd); f.SetResolution(32); f.SetBitsPerAxis(8); f.SetModeToNonuniform(); f.Update()
print(f.GetOutput().GetNumberOfSamples(), f.GetOutput().GetNumberOfBricks())
w = vtkOBufferWriter(); w.SetInputData(f.GetOutput()); w.SetFileName("Testing/Data/obuf/spiral-version1.obuf"); w.Write()
