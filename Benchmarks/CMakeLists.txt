# The benchmark programs of the foundation issue (never part of pass/fail). Each prints one
# JSON document to stdout; run_foundation.sh runs them and plot_foundation.py draws the plots.
set(obuffer_benchmark_definitions "OBUFFER_DATA_DIR=\"${OBUFFER_DATA_DIR}\""
  "OBUFFER_SOURCE_DIR=\"${obuffer_source_dir}\"")

add_executable(BenchmarkPointConversion BenchmarkPointConversion.cxx)
target_link_libraries(BenchmarkPointConversion PRIVATE
  OBuffer::DataModel OBuffer::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::FiltersCore
  VTK::IOGeometry VTK::IOPLY)
target_compile_definitions(BenchmarkPointConversion PRIVATE ${obuffer_benchmark_definitions})

# Not a benchmark: fingerprints of the conversion output, to show that an optimization keeps
# it bit-identical and independent of the number of threads (see README.md).
add_executable(CheckConversionIdentity CheckConversionIdentity.cxx)
target_link_libraries(CheckConversionIdentity PRIVATE
  OBuffer::DataModel OBuffer::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::FiltersCore
  VTK::IOGeometry VTK::IOPLY)
target_compile_definitions(CheckConversionIdentity PRIVATE ${obuffer_benchmark_definitions})

# Position storage against OpenVDB Points: OpenVDB is linked here only. Debian's
# FindOpenVDB.cmake (lib/<arch>/cmake/OpenVDB) stops with an error unless the Boost iostreams
# CMake package (libboost-iostreams-dev) is installed, although nothing here needs it, so the
# library is found directly: libopenvdb, its headers, and the TBB and Imath its headers use.
find_path(OBUFFER_OPENVDB_INCLUDE_DIR openvdb/openvdb.h)
find_library(OBUFFER_OPENVDB_LIBRARY openvdb)
find_package(TBB CONFIG QUIET)
find_package(Imath CONFIG QUIET)
if (OBUFFER_OPENVDB_INCLUDE_DIR AND OBUFFER_OPENVDB_LIBRARY AND TARGET TBB::tbb AND TARGET Imath::Imath)
  message(STATUS "OpenVDB for BenchmarkPositionStorage: ${OBUFFER_OPENVDB_LIBRARY}")
  add_executable(BenchmarkPositionStorage BenchmarkPositionStorage.cxx)
  target_include_directories(BenchmarkPositionStorage SYSTEM PRIVATE "${OBUFFER_OPENVDB_INCLUDE_DIR}")
  target_link_libraries(BenchmarkPositionStorage PRIVATE
    OBuffer::DataModel OBuffer::Filters OBuffer::IO
    VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::FiltersCore
    VTK::IOGeometry VTK::IOPLY VTK::zlib
    "${OBUFFER_OPENVDB_LIBRARY}" TBB::tbb Imath::Imath)
  target_compile_definitions(BenchmarkPositionStorage PRIVATE ${obuffer_benchmark_definitions})
else ()
  message(STATUS "OpenVDB (libopenvdb-dev with TBB and Imath) not found: "
    "BenchmarkPositionStorage is not built.")
endif ()

# The mesh issue: triangle meshes to O-buffers against vtkQuadricClustering and OpenVDB's
# meshToLevelSet (BenchmarkMeshConversion.cxx, run_mesh.sh). OpenVDB is found directly
# (library, headers, the TBB and Imath they use): Debian's FindOpenVDB.cmake wants Boost.
find_path(OBUFFER_OPENVDB_INCLUDE_DIR openvdb/openvdb.h)
find_library(OBUFFER_OPENVDB_LIBRARY openvdb)
find_package(TBB CONFIG QUIET)
find_package(Imath CONFIG QUIET)
if (OBUFFER_OPENVDB_INCLUDE_DIR AND OBUFFER_OPENVDB_LIBRARY AND TARGET TBB::tbb AND TARGET Imath::Imath)
  add_executable(BenchmarkMeshConversion BenchmarkMeshConversion.cxx)
  target_include_directories(BenchmarkMeshConversion SYSTEM PRIVATE "${OBUFFER_OPENVDB_INCLUDE_DIR}")
  target_link_libraries(BenchmarkMeshConversion PRIVATE
    OBuffer::DataModel OBuffer::Filters OBuffer::IO
    VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::FiltersCore
    VTK::FiltersModeling VTK::IOGeometry VTK::IOPLY
    "${OBUFFER_OPENVDB_LIBRARY}" TBB::tbb Imath::Imath)
  target_compile_definitions(BenchmarkMeshConversion PRIVATE
    "OBUFFER_DATA_DIR=\"${OBUFFER_DATA_DIR}\"")
else ()
  message(STATUS "OpenVDB (libopenvdb-dev with TBB and Imath) not found: "
    "BenchmarkMeshConversion is not built.")
endif ()

# The hybrid-splatting issue: vtkOBufferVolumeMapper against FixedPoint, the GPU ray caster
# (with dual depth peeling) and vtkPointGaussianMapper (run_rendering.sh, under a display).
add_executable(BenchmarkHybridRendering BenchmarkHybridRendering.cxx)
target_link_libraries(BenchmarkHybridRendering PRIVATE
  OBuffer::DataModel OBuffer::Filters OBuffer::Rendering
  VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore VTK::FiltersGeneral
  VTK::FiltersModeling VTK::IOGeometry VTK::IOImage VTK::IOXML VTK::RenderingCore
  VTK::RenderingOpenGL2 VTK::RenderingVolume VTK::RenderingVolumeOpenGL2
  VTK::InteractionStyle)
# The factory overrides of the OpenGL modules (render window, FixedPoint's display helper, the
# GPU ray caster) are this program's to register, as in any VTK program.
vtk_module_autoinit(TARGETS BenchmarkHybridRendering MODULES
  VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle)
target_include_directories(BenchmarkHybridRendering PRIVATE "${obuffer_source_dir}/Testing/Cxx")
target_compile_definitions(BenchmarkHybridRendering PRIVATE
  "OBUFFER_DATA_DIR=\"${OBUFFER_DATA_DIR}\"")
