// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferConversionFilter.h"

vtkOBufferConversionFilter::vtkOBufferConversionFilter() = default;
vtkOBufferConversionFilter::~vtkOBufferConversionFilter() = default;

void vtkOBufferConversionFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  static const char* modes[] = { "Uniform", "Nonuniform", "Adaptive" };
  os << indent << "Spacing: (" << this->Spacing[0] << ", " << this->Spacing[1] << ", "
     << this->Spacing[2] << ")\n";
  os << indent << "Bounds: (" << this->Bounds[0] << ", " << this->Bounds[1] << ", "
     << this->Bounds[2] << ", " << this->Bounds[3] << ", " << this->Bounds[4] << ", "
     << this->Bounds[5] << ")\n";
  os << indent << "BitsPerAxis: " << this->BitsPerAxis << "\n";
  os << indent << "Mode: " << modes[this->Mode] << "\n";
  os << indent << "MaximumError: " << this->MaximumError << "\n";
  os << indent << "MaximumLevel: " << this->MaximumLevel << "\n";
}
