// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferAlgorithm.h"

#include "vtkDemandDrivenPipeline.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkOBuffer.h"

vtkOBufferAlgorithm::vtkOBufferAlgorithm() = default;
vtkOBufferAlgorithm::~vtkOBufferAlgorithm() = default;

vtkOBuffer* vtkOBufferAlgorithm::GetOBufferOutput(int port)
{
  return vtkOBuffer::SafeDownCast(this->GetOutputDataObject(port));
}

vtkTypeBool vtkOBufferAlgorithm::ProcessRequest(
  vtkInformation* request, vtkInformationVector** inInfo, vtkInformationVector* outInfo)
{
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA_OBJECT()))
  {
    return this->RequestDataObject(request, inInfo, outInfo);
  }
  return this->Superclass::ProcessRequest(request, inInfo, outInfo);
}

int vtkOBufferAlgorithm::RequestDataObject(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outInfo)
{
  for (int port = 0; port < this->GetNumberOfOutputPorts(); ++port)
  {
    vtkInformation* info = outInfo->GetInformationObject(port);
    if (!vtkOBuffer::SafeDownCast(info->Get(vtkDataObject::DATA_OBJECT())))
    {
      vtkNew<vtkOBuffer> output;
      info->Set(vtkDataObject::DATA_OBJECT(), output);
    }
  }
  return 1;
}

void vtkOBufferAlgorithm::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
}
