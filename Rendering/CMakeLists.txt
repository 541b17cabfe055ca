set(classes
  vtkOBufferVolumeMapper)

# The splatting engine and the image's display in plain C++ (TTK's core/base split), not
# wrapped.
set(nowrap_sources
  OBufferImageDisplay.cxx
  OBufferSplatRenderer.cxx)
set(nowrap_headers
  OBufferImageDisplay.h
  OBufferSplatRenderer.h)

vtk_module_add_module(OBuffer::Rendering
  CLASSES ${classes}
  SOURCES ${nowrap_sources}
  PRIVATE_HEADERS ${nowrap_headers})
