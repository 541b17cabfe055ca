// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferToPolyData.h"

#include "vtkCellArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkOBuffer.h"
#include "vtkOBufferPositionArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"

#include <numeric>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkOBufferToPolyData);

vtkOBufferToPolyData::vtkOBufferToPolyData() = default;
vtkOBufferToPolyData::~vtkOBufferToPolyData() = default;

namespace
{
/// Removes the arrays whose names `structure` accepts (the O-buffer's own).
void RemoveArrays(vtkFieldData* data, bool (*structure)(const char*))
{
  std::vector<std::string> names;
  for (int a = 0; a < data->GetNumberOfArrays(); ++a)
  {
    const char* name = data->GetArrayName(a);
    if (structure(name))
    {
      names.emplace_back(name);
    }
  }
  for (const std::string& name : names)
  {
    data->RemoveArray(name.c_str());
  }
}
} // namespace

int vtkOBufferToPolyData::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* inputData = vtkPolyData::GetData(inputVector[0]);
  vtkPolyData* output = vtkPolyData::GetData(outputVector);
  vtkNew<vtkOBuffer> input;
  std::string why;
  if (!input->Adopt(inputData, &why))
  {
    vtkErrorMacro("The input is not an O-buffer: " << why);
    return 0;
  }
  const vtkIdType n = input->GetNumberOfSamples();
  auto* positions = vtkOBufferPositionArray::SafeDownCast(input->GetPoints()->GetData());

  vtkNew<vtkPoints> points;
  if (this->OutputPointsPrecision == SINGLE_PRECISION)
  {
    vtkNew<vtkFloatArray> xyz;
    xyz->SetNumberOfComponents(3);
    xyz->SetNumberOfTuples(n);
    positions->DecodeAll(xyz->GetPointer(0));
    points->SetData(xyz);
  }
  else
  {
    vtkNew<vtkDoubleArray> xyz;
    xyz->SetNumberOfComponents(3);
    xyz->SetNumberOfTuples(n);
    positions->DecodeAll(xyz->GetPointer(0));
    points->SetData(xyz);
  }
  output->SetPoints(points);
  this->UpdateProgress(0.5);

  output->GetPointData()->ShallowCopy(input->GetPointData());
  // The executive has already passed the input's field data on; keep or drop the O-buffer's.
  output->GetFieldData()->ShallowCopy(input->GetFieldData());
  if (!this->PassOBufferArrays)
  {
    RemoveArrays(output->GetPointData(), vtkOBuffer::IsStructurePointArrayName);
    RemoveArrays(output->GetFieldData(), vtkOBuffer::IsStructureFieldArrayName);
  }

  if (this->GenerateVertices)
  {
    vtkNew<vtkIdTypeArray> offsets;
    offsets->SetNumberOfValues(n + 1);
    std::iota(offsets->GetPointer(0), offsets->GetPointer(0) + n + 1, vtkIdType(0));
    vtkNew<vtkIdTypeArray> connectivity;
    connectivity->SetNumberOfValues(n);
    std::iota(connectivity->GetPointer(0), connectivity->GetPointer(0) + n, vtkIdType(0));
    vtkNew<vtkCellArray> verts;
    verts->SetData(offsets, connectivity);
    output->SetVerts(verts);
  }
  this->UpdateProgress(1.0);
  return 1;
}

void vtkOBufferToPolyData::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "GenerateVertices: " << this->GenerateVertices << "\n";
  os << indent << "PassOBufferArrays: " << this->PassOBufferArrays << "\n";
  os << indent << "OutputPointsPrecision: " << this->OutputPointsPrecision << "\n";
}
