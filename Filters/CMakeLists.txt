set(classes
  vtkCoarsenOBuffer
  vtkImageDataToOBuffer
  vtkMergeOBuffers
  vtkOBufferConversionFilter
  vtkOBufferErrorMetrics
  vtkOBufferToPolyData
  vtkPolyDataToOBuffer)

# The algorithms in plain C++ (TTK's core/base split), not wrapped.
set(nowrap_sources
  OBufferMeshSampler.cxx)
set(nowrap_headers
  OBufferGeometry.h
  OBufferMeshSampler.h)

vtk_module_add_module(OBuffer::Filters
  CLASSES ${classes}
  SOURCES ${nowrap_sources}
  PRIVATE_HEADERS ${nowrap_headers})
