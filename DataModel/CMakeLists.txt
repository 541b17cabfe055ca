set(classes
  vtkOBuffer
  vtkOBufferAlgorithm
  vtkOBufferBuilder)

# Not wrapped: plain C++ (OBufferGrid.h) and a vtkGenericDataArray subclass, which is a
# vtkDataArray to Python and needs nothing more.
set(nowrap_classes
  vtkOBufferPositionArray)
set(nowrap_headers
  OBufferBulkAllocator.h
  OBufferGrid.h
  OBufferPrefetch.h
  OBufferRadixSort.h)

vtk_module_add_module(OBuffer::DataModel
  CLASSES ${classes}
  NOWRAP_CLASSES ${nowrap_classes}
  NOWRAP_HEADERS ${nowrap_headers})
