set(classes
  vtkOBufferReader
  vtkOBufferWriter
  vtkRangeGridPLYReader)

vtk_module_add_module(OBuffer::IO
  CLASSES ${classes}
  NOWRAP_HEADERS OBufferFileFormat.h)
