# filled in below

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
