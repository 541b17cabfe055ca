// SPDX-License-Identifier: BSD-3-Clause
#include "vtkPolyDataToOBuffer.h"

#include "OBufferGrid.h"
#include "vtkDataArrayRange.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"

#include <atomic>
#include <cmath>

vtkStandardNewMacro(vtkPolyDataToOBuffer);

namespace
{
/// Index of the first point with a non-finite coordinate, or -1.
vtkIdType FirstNonFinitePoint(vtkPoints* points)
{
  const vtkIdType n = points->GetNumberOfPoints();
  std::atomic<vtkIdType> first(n);
  vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
    double x[3];
    for (vtkIdType i = begin; i < end && i < first.load(std::memory_order_relaxed); ++i)
    {
      points->GetPoint(i, x);
      if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2]))
      {
        vtkIdType seen = first.load();
        while (i < seen && !first.compare_exchange_weak(seen, i))
        {
        }
        return;
      }
    }
  });
  return first.load() == n ? -1 : first.load();
}
} // namespace

vtkPolyDataToOBuffer::vtkPolyDataToOBuffer() = default;
vtkPolyDataToOBuffer::~vtkPolyDataToOBuffer() = default;

int vtkPolyDataToOBuffer::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0]);
  vtkOBuffer* output = vtkOBuffer::GetData(outputVector);
  this->NumberOfDroppedPoints = 0;
  if (!input || !output)
  {
    vtkErrorMacro("Missing input or output.");
    return 0;
  }
  vtkPoints* points = input->GetPoints();
  const vtkIdType n = points ? points->GetNumberOfPoints() : 0;
  if (n == 0)
  {
    vtkErrorMacro("The input has no points: there is nothing to convert.");
    return 0;
  }
  if (input->GetNumberOfPolys() > 0 || input->GetNumberOfStrips() > 0)
  {
    vtkErrorMacro("The input has polygons: surface conversion is not available in this build; "
                  "convert its points as a point cloud (vtkVertexGlyphFilter) instead.");
    return 0;
  }
  if (this->Mode == ADAPTIVE)
  {
    vtkErrorMacro("Adaptive mode refines cells against a surface; a point cloud has none. "
                  "Use uniform or nonuniform mode.");
    return 0;
  }
  const vtkIdType bad = FirstNonFinitePoint(points);
  if (bad >= 0)
  {
    vtkErrorMacro("Input point " << bad << " has a NaN or infinite coordinate.");
    return 0;
  }
  this->UpdateProgress(0.1);

  int invertedAxes = 0;
  for (int a = 0; a < 3; ++a)
  {
    invertedAxes += this->Bounds[2 * a] > this->Bounds[2 * a + 1] ? 1 : 0;
  }
  if (invertedAxes == 1 || invertedAxes == 2)
  {
    vtkErrorMacro("Bounds are inverted on " << invertedAxes
                                            << " axis(es): each minimum must not exceed its "
                                               "maximum (leave all three inverted for 'unset').");
    return 0;
  }
  const bool explicitBounds = invertedAxes == 0;
  const bool spacingUnset = this->Spacing[0] == 0.0 && this->Spacing[1] == 0.0 &&
    this->Spacing[2] == 0.0;
  for (int a = 0; a < 3 && !spacingUnset; ++a)
  {
    if (!(this->Spacing[a] > 0.0) || !std::isfinite(this->Spacing[a]))
    {
      vtkErrorMacro("Spacing must be positive and finite on every axis, or (0, 0, 0) to fit "
                    "the grid from Resolution.");
      return 0;
    }
  }
  double bounds[6];
  if (explicitBounds)
  {
    std::copy(this->Bounds, this->Bounds + 6, bounds);
  }
  else
  {
    points->GetBounds(bounds);
  }
  obuffer::Grid grid;
  if (const char* why =
        obuffer::FitGrid(bounds, this->Resolution, spacingUnset ? nullptr : this->Spacing, 3,
          this->BitsPerAxis, grid);
      *why)
  {
    vtkErrorMacro("Cannot fit a base grid to " << (explicitBounds ? "Bounds" : "the input")
                                               << ": " << why << ".");
    return 0;
  }

  vtkNew<vtkOBufferBuilder> builder;
  builder->SetGrid(grid);
  builder->SetCellRule(
    this->Mode == UNIFORM ? vtkOBufferBuilder::KEEP_NEAREST : vtkOBufferBuilder::KEEP_ALL);
  builder->SetNumberOfSamples(n);
  std::atomic<vtkIdType> dropped(0);
  vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
    double x[3];
    vtkIdType out = 0;
    for (vtkIdType i = begin; i < end; ++i)
    {
      points->GetPoint(i, x);
      out += builder->SetSample(i, x) ? 0 : 1;
    }
    dropped += out;
  });
  this->NumberOfDroppedPoints = dropped.load();
  if (this->NumberOfDroppedPoints > 0)
  {
    vtkWarningMacro(<< this->NumberOfDroppedPoints << " of " << n
                    << " points lie outside the base grid and were dropped.");
  }
  this->UpdateProgress(0.5);

  builder->GetSampleData()->ShallowCopy(input->GetPointData());
  if (!builder->Finalize(output))
  {
    vtkErrorMacro("Could not build the O-buffer.");
    return 0;
  }
  this->UpdateProgress(1.0);
  return 1;
}

void vtkPolyDataToOBuffer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "Spacing: (" << this->Spacing[0] << ", " << this->Spacing[1] << ", "
     << this->Spacing[2] << ")\n";
  os << indent << "Bounds: (" << this->Bounds[0] << ", " << this->Bounds[1] << ", "
     << this->Bounds[2] << ", " << this->Bounds[3] << ", " << this->Bounds[4] << ", "
     << this->Bounds[5] << ")\n";
  os << indent << "BitsPerAxis: " << this->BitsPerAxis << "\n";
  os << indent << "Mode: " << this->Mode << "\n";
  os << indent << "MaximumError: " << this->MaximumError << "\n";
}
