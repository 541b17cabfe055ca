# Install the VTK build, build Examples/Cxx against the installation with find_package(OBuffer),
# run it on a bunny scan and check what it prints.
file(REMOVE_RECURSE "${WORK_DIR}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix"
  RESULT_VARIABLE result OUTPUT_QUIET)
if (NOT result EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${result}")
endif ()
# A sanitizer build's libraries need the consumer linked with the same runtime.
set(link_flags "")
if (SANITIZERS)
  set(link_flags "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif ()
execute_process(COMMAND "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/Examples/Cxx" -B "${WORK_DIR}/build"
  -G Ninja "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix" -DCMAKE_BUILD_TYPE=Release ${link_flags}
  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if (NOT result EQUAL 0)
  message(FATAL_ERROR "configuring the example failed:\n${out}\n${err}")
endif ()
execute_process(COMMAND "${CMAKE_COMMAND}" --build "${WORK_DIR}/build"
  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if (NOT result EQUAL 0)
  message(FATAL_ERROR "building the example failed:\n${out}\n${err}")
endif ()
execute_process(COMMAND "${WORK_DIR}/build/PointCloudToOBuffer"
  "${DATA_DIR}/bunny_scans/bun000.ply" "${WORK_DIR}/bun000.obuf" 256 8
  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if (NOT result EQUAL 0 OR NOT out MATCHES "^40256 samples on a 256 x")
  message(FATAL_ERROR "the example failed (${result}):\n${out}\n${err}")
endif ()
message(STATUS "${out}")
