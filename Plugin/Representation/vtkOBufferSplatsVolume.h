// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBufferSplatsVolume
 * @brief   The prop of vtkOBufferSplatsRepresentation: a vtkPVLODVolume that keeps
 *          vtkOBufferVolumeMapper out of dual depth peeling.
 *
 * ParaView renders volumes inside the dual depth peeling pass when the view has translucent
 * geometry (UseDepthPeeling and DepthPeelingForVolumes, both on by default). That pass peels
 * volumes through the GPU ray caster's shaders; a mapper that draws a finished image, as
 * vtkOBufferVolumeMapper does, would be drawn into every peel's buffers. Inside that pass this
 * prop draws nothing (so the pass stops peeling volumes) and draws the splats in the overlay
 * step of the same frame instead, over the translucent geometry and against the opaque depth
 * buffer: what ParaView shows for volumes with DepthPeelingForVolumes off. Everywhere else it
 * is a plain vtkPVLODVolume, drawn in the volume pass.
 */
#ifndef vtkOBufferSplatsVolume_h
#define vtkOBufferSplatsVolume_h

#include "vtkOBufferParaViewRepresentationModule.h" // for export macro
#include "vtkPVLODVolume.h"

class VTKOBUFFERPARAVIEWREPRESENTATION_EXPORT vtkOBufferSplatsVolume : public vtkPVLODVolume
{
public:
  static vtkOBufferSplatsVolume* New();
  vtkTypeMacro(vtkOBufferSplatsVolume, vtkPVLODVolume);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  int RenderVolumetricGeometry(vtkViewport* viewport) override;
  int RenderOverlay(vtkViewport* viewport) override;

  /// Whether the last frame's splats were drawn in the overlay step (inside depth peeling).
  vtkGetMacro(LastRenderedInOverlay, bool);

protected:
  vtkOBufferSplatsVolume() = default;
  ~vtkOBufferSplatsVolume() override = default;

  /// True while a vtkDualDepthPeelingPass renders this prop.
  bool InsideDepthPeeling();

  bool Deferred = false;
  bool LastRenderedInOverlay = false;

private:
  vtkOBufferSplatsVolume(const vtkOBufferSplatsVolume&) = delete;
  void operator=(const vtkOBufferSplatsVolume&) = delete;
};

#endif
