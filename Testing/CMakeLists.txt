# Tests of the VTK build. Each folder owns its tests:
#   Cxx/     GoogleTest units and baseline-image tests (label "render" when they draw)
#   Python/  tests run by /usr/bin/python3 against the wrapped package
#   Fuzz/    the libFuzzer target of the .obuf reader (built only with clang) and its corpus
# The ParaView build has its own tests in ParaView/.
find_package(GTest REQUIRED)
include(GoogleTest)

set(OBUFFER_BASELINE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/Data/Baseline")
set(OBUFFER_TEMP_DIR "${CMAKE_BINARY_DIR}/Testing/Temporary")
# Cxx/OBufferTestUtilities.h, shared by the GoogleTest programs of every folder.
set(OBUFFER_TEST_UTILITIES_DIR "${CMAKE_CURRENT_SOURCE_DIR}/Cxx")
file(MAKE_DIRECTORY "${OBUFFER_TEMP_DIR}")

# obuffer_add_gtest(<name> SOURCES ... [LIBRARIES ...] [LABELS ...])
function (obuffer_add_gtest name)
  cmake_parse_arguments(arg "" "" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${arg_LIBRARIES})
  target_include_directories(${name} PRIVATE "${OBUFFER_TEST_UTILITIES_DIR}")
  # Object factories (OpenGL render windows, ...) of the VTK modules the test links.
  vtk_module_autoinit(TARGETS ${name} MODULES ${arg_LIBRARIES})
  target_compile_definitions(${name} PRIVATE
    "OBUFFER_DATA_DIR=\"${OBUFFER_DATA_DIR}\""
    "OBUFFER_BASELINE_DIR=\"${OBUFFER_BASELINE_DIR}\""
    "OBUFFER_TEMP_DIR=\"${OBUFFER_TEMP_DIR}\"")
  set(labels unit ${arg_LABELS})
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${labels}" TIMEOUT 600)
endfunction ()

add_subdirectory(Cxx)
add_subdirectory(Python)

# An installed OBuffer is found by find_package and builds Examples/Cxx, which then runs.
add_test(NAME Install.FindPackageExample
  COMMAND "${CMAKE_COMMAND}"
    "-DBUILD_DIR=${CMAKE_BINARY_DIR}"
    "-DSOURCE_DIR=${CMAKE_SOURCE_DIR}"
    "-DWORK_DIR=${OBUFFER_TEMP_DIR}/install-example"
    "-DDATA_DIR=${OBUFFER_DATA_DIR}"
    "-DSANITIZERS=${OBUFFER_ENABLE_SANITIZERS}"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/InstallAndBuildExample.cmake")
set_tests_properties(Install.FindPackageExample PROPERTIES LABELS "install" TIMEOUT 900)
if (EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/Fuzz/CMakeLists.txt")
  add_subdirectory(Fuzz)
endif ()
