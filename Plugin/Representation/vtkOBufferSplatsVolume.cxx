// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferSplatsVolume.h"

#include "vtkDualDepthPeelingPass.h"
#include "vtkInformation.h"
#include "vtkInformationObjectBaseVectorKey.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLRenderPass.h"

vtkStandardNewMacro(vtkOBufferSplatsVolume);

bool vtkOBufferSplatsVolume::InsideDepthPeeling()
{
  vtkInformation* keys = this->GetPropertyKeys();
  vtkInformationObjectBaseVectorKey* passes = vtkOpenGLRenderPass::RenderPasses();
  if (!keys || !keys->Has(passes))
  {
    return false;
  }
  for (int i = 0; i < passes->Length(keys); ++i)
  {
    if (vtkDualDepthPeelingPass::SafeDownCast(passes->Get(keys, i)))
    {
      return true;
    }
  }
  return false;
}

int vtkOBufferSplatsVolume::RenderVolumetricGeometry(vtkViewport* viewport)
{
  if (this->InsideDepthPeeling())
  {
    this->Deferred = true;
    return 0; // nothing drawn: the peeling pass stops asking
  }
  this->Deferred = false;
  this->LastRenderedInOverlay = false;
  return this->Superclass::RenderVolumetricGeometry(viewport);
}

int vtkOBufferSplatsVolume::RenderOverlay(vtkViewport* viewport)
{
  if (!this->Deferred)
  {
    return this->Superclass::RenderOverlay(viewport);
  }
  this->Deferred = false;
  this->LastRenderedInOverlay = true;
  return this->Superclass::RenderVolumetricGeometry(viewport);
}

void vtkOBufferSplatsVolume::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "LastRenderedInOverlay: " << this->LastRenderedInOverlay << "\n";
}
