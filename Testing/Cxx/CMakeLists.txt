obuffer_add_gtest(TestOBufferGrid
  SOURCES TestOBufferGrid.cxx
  LIBRARIES OBuffer::DataModel)

obuffer_add_gtest(TestOBufferRadixSort
  SOURCES TestOBufferRadixSort.cxx
  LIBRARIES OBuffer::DataModel VTK::CommonCore)

obuffer_add_gtest(TestOBuffer
  SOURCES TestOBuffer.cxx
  LIBRARIES OBuffer::DataModel VTK::CommonCore VTK::CommonDataModel VTK::CommonMath)

obuffer_add_gtest(TestPointsToOBuffer
  SOURCES TestPointsToOBuffer.cxx
  LIBRARIES OBuffer::DataModel OBuffer::Filters VTK::IOPLY VTK::CommonMath)

obuffer_add_gtest(TestRenderBunnyScan
  SOURCES TestRenderBunnyScan.cxx
  LIBRARIES OBuffer::DataModel OBuffer::Filters VTK::IOPLY VTK::RenderingCore VTK::RenderingOpenGL2
    VTK::TestingRendering VTK::InteractionStyle
  LABELS render)

obuffer_add_gtest(TestOBufferErrorMetrics
  SOURCES TestOBufferErrorMetrics.cxx
  LIBRARIES OBuffer::DataModel OBuffer::Filters VTK::CommonMath VTK::CommonTransforms
    VTK::FiltersCore VTK::FiltersGeneral VTK::FiltersSources VTK::IOGeometry)

obuffer_add_gtest(TestMeshToOBuffer
  SOURCES TestMeshToOBuffer.cxx
  LIBRARIES OBuffer::DataModel OBuffer::Filters VTK::CommonMath VTK::CommonTransforms
    VTK::FiltersCore VTK::FiltersGeneral VTK::FiltersSources)

obuffer_add_gtest(TestRenderBunnyMesh
  SOURCES TestRenderBunnyMesh.cxx
  LIBRARIES OBuffer::DataModel OBuffer::Filters VTK::IOGeometry VTK::RenderingCore
    VTK::RenderingOpenGL2 VTK::TestingRendering VTK::InteractionStyle
  LABELS render)

obuffer_add_gtest(TestMergeOBuffers
  SOURCES TestMergeOBuffers.cxx
  LIBRARIES OBuffer::DataModel OBuffer::Filters VTK::CommonMath VTK::FiltersCore
    VTK::FiltersSources)

obuffer_add_gtest(TestCoarsenOBuffer
  SOURCES TestCoarsenOBuffer.cxx
  LIBRARIES OBuffer::DataModel OBuffer::Filters VTK::CommonDataModel VTK::CommonMath
    VTK::FiltersCore VTK::FiltersSources)

obuffer_add_gtest(TestRangeGridReader
  SOURCES TestRangeGridReader.cxx
  LIBRARIES OBuffer::IO VTK::CommonMath VTK::IOGeometry VTK::IOPLY)

obuffer_add_gtest(TestImageDataToOBuffer
  SOURCES TestImageDataToOBuffer.cxx
  LIBRARIES OBuffer::DataModel OBuffer::Filters OBuffer::IO VTK::CommonMath VTK::CommonSystem
    VTK::IOGeometry VTK::IOImage VTK::ImagingCore VTK::ImagingGeneral)

obuffer_add_gtest(TestSplatMapperStability
  SOURCES TestSplatMapperStability.cxx
  LIBRARIES OBuffer::DataModel OBuffer::Filters OBuffer::Rendering VTK::FiltersSources VTK::RenderingCore
    VTK::RenderingOpenGL2 VTK::RenderingVolume VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle
  LABELS render)

obuffer_add_gtest(TestAdaptiveOBuffer
  SOURCES TestAdaptiveOBuffer.cxx
  LIBRARIES OBuffer::DataModel OBuffer::Filters OBuffer::IO VTK::CommonMath VTK::FiltersCore
    VTK::FiltersSources)

obuffer_add_gtest(TestSplatMapperReferences
  SOURCES TestSplatMapperReferences.cxx
  LIBRARIES OBuffer::DataModel OBuffer::Filters OBuffer::Rendering VTK::FiltersCore
    VTK::FiltersGeneral VTK::FiltersSources VTK::IOImage VTK::IOXML VTK::RenderingCore
    VTK::RenderingOpenGL2 VTK::RenderingVolume VTK::RenderingVolumeOpenGL2 VTK::TestingRendering
    VTK::InteractionStyle
  LABELS render)

obuffer_add_gtest(TestOBufferGeometry
  SOURCES TestOBufferGeometry.cxx
  LIBRARIES OBuffer::Filters VTK::CommonCore VTK::CommonMath)
