# Tests of the ParaView plugin build (OBUFFER_BUILD_PARAVIEW_PLUGIN=ON), run by ctest in
# build-paraview/. They use the real ParaView: pvpython, its plugin manager and its VTK.
#
# Each command goes through scripts/paraview-env.sh (ParaView's Python files overlaid when the
# Debian trap hides them; a no-op otherwise or when already inside) and with-display.sh (the
# caller's DISPLAY, or a private Xvfb), so `ctest` works from a plain root shell too;
# scripts/build-paraview.sh runs it the same way.

set(obuffer_paraview_temp_dir "${CMAKE_BINARY_DIR}/Testing/Temporary")
file(MAKE_DIRECTORY "${obuffer_paraview_temp_dir}")

# vtkTesting's threshold for the image comparisons: the limit on vtkImageDifference's
# thresholded error, a sum over the image of the pixel colour differences that exceed its
# per-pixel tolerance, after its search over one-pixel shifts. 10 is VTK's and ParaView's usual
# value. The same renderer drawing the same scene gives 0; swapping the two baselines gives
# about 2900.
set(OBUFFER_PARAVIEW_IMAGE_THRESHOLD 10 CACHE STRING
  "vtkTesting threshold of the ParaView baseline image tests")

add_test(
  NAME    ParaView.OBufferPlugin
  COMMAND "${obuffer_source_dir}/scripts/paraview-env.sh"
          "${CMAKE_CURRENT_SOURCE_DIR}/with-display.sh"
          "$<TARGET_FILE:ParaView::pvpython>" --dr --force-offscreen-rendering
          "${CMAKE_CURRENT_SOURCE_DIR}/TestOBufferPlugin.py"
          --plugin       "$<TARGET_FILE:OBuffer>"
          --plugin-xml   "${obuffer_source_dir}/plugin.xml"
          --data         "${OBUFFER_DATA_DIR}"
          --baseline-dir "${OBUFFER_DATA_DIR}/Baseline"
          --temp-dir     "${obuffer_paraview_temp_dir}"
          --threshold    "${OBUFFER_PARAVIEW_IMAGE_THRESHOLD}")
set_tests_properties(ParaView.OBufferPlugin PROPERTIES
  LABELS "paraview;render"
  TIMEOUT 600
  # No user settings (--dr), no plugins from the environment: only the plugin under test.
  ENVIRONMENT "PV_PLUGIN_PATH=;PV_PLUGIN_CONFIG_FILE=")

# "O-Buffer Splats" (Plugin/Representation): default representation, Solid Color, colouring by a
# point array through the colour map editor's transfer functions, the baseline
# ParaViewOBufferSplats.png, translucent geometry with depth peeling, a non-O-buffer input.
add_test(
  NAME    ParaView.OBufferSplatsRepresentation
  COMMAND "${obuffer_source_dir}/scripts/paraview-env.sh"
          "${CMAKE_CURRENT_SOURCE_DIR}/with-display.sh"
          "$<TARGET_FILE:ParaView::pvpython>" --dr --force-offscreen-rendering
          "${CMAKE_CURRENT_SOURCE_DIR}/TestOBufferSplatsRepresentation.py"
          --plugin       "$<TARGET_FILE:OBuffer>"
          --data         "${OBUFFER_DATA_DIR}"
          --baseline-dir "${OBUFFER_DATA_DIR}/Baseline"
          --temp-dir     "${obuffer_paraview_temp_dir}"
          --threshold    "${OBUFFER_PARAVIEW_IMAGE_THRESHOLD}")
set_tests_properties(ParaView.OBufferSplatsRepresentation PROPERTIES
  LABELS "paraview;render"
  TIMEOUT 600
  ENVIRONMENT "PV_PLUGIN_PATH=;PV_PLUGIN_CONFIG_FILE=")
