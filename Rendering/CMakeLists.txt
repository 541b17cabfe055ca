set(classes
  vtkOBufferVolumeMapper)

# The splatting engine in plain C++ (TTK's core/base split), not wrapped.
set(nowrap_sources
  OBufferSplatRenderer.cxx)
set(nowrap_headers
  OBufferSplatRenderer.h)

vtk_module_add_module(OBuffer::Rendering
  CLASSES ${classes}
  SOURCES ${nowrap_sources}
  PRIVATE_HEADERS ${nowrap_headers})
