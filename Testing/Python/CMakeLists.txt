# Python tests, run with VTK's interpreter (/usr/bin/python3 on Debian) and the wrapped package.
set(obuffer_python_path "${CMAKE_BINARY_DIR}/${obuffer_python_destination}")
foreach (test IN ITEMS TestPointCloudPipeline TestErrorMetrics TestMergeOBuffers TestImageDataToOBuffer
    TestCoarsenOBuffer)
  add_test(NAME Python.${test}
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/${test}.py")
  set_tests_properties(Python.${test} PROPERTIES
    LABELS "python"
    TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${obuffer_python_path};OBUFFER_DATA_DIR=${OBUFFER_DATA_DIR}")
endforeach ()
