set(classes
  vtkOBufferToPolyData
  vtkPolyDataToOBuffer)

vtk_module_add_module(OBuffer::Filters
  CLASSES ${classes})
