set(classes
  vtkOBufferReader
  vtkOBufferWriter)

vtk_module_add_module(OBuffer::IO
  CLASSES ${classes}
  NOWRAP_HEADERS OBufferFileFormat.h)
