# The representation behind "O-Buffer Splats" in ParaView's Representation combo, and its prop.
# It derives from ParaView's vtkVolumeRepresentation (ParaView::RemotingViews), so it exists
# only in the plugin build; the VTK build's module scan leaves Plugin/ out.
vtk_module_add_module(OBuffer::ParaViewRepresentation
  CLASSES
    vtkOBufferSplatsRepresentation
    vtkOBufferSplatsVolume)
