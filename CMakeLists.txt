# One tree, two builds (as TTK's CMake/config.cmake does):
#   - default: against Debian's VTK 9.1, with Python wrapping as the package `obuffer`;
#   - OBUFFER_BUILD_PARAVIEW_PLUGIN=ON: the same modules as the ParaView 5.11 plugin `OBuffer`,
#     linked to ParaView's own VTK (libraries *-pv5.11.so), never to Debian's VTK 9.1.
cmake_minimum_required(VERSION 3.16)
project(OBuffer VERSION 0.1.0 LANGUAGES C CXX)

include(GNUInstallDirs)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()
set(BUILD_SHARED_LIBS ON CACHE BOOL "Plugins and wrapped modules must be shared" FORCE)

option(OBUFFER_BUILD_PARAVIEW_PLUGIN "Build the ParaView 5.11 plugin instead of the VTK 9.1 modules" OFF)
option(OBUFFER_BUILD_TESTING "Build the tests" ON)
option(OBUFFER_BUILD_BENCHMARKS "Build the benchmark programs (VTK build only)" ON)
option(OBUFFER_ENABLE_SANITIZERS "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")

add_compile_options(-Wall -Wextra)
if (OBUFFER_ENABLE_SANITIZERS)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif ()

set(obuffer_source_dir "${CMAKE_CURRENT_SOURCE_DIR}")
set(OBUFFER_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/Testing/Data")

if (OBUFFER_BUILD_PARAVIEW_PLUGIN)
  # A bare find_package(ParaView) drags in HDF5 and more Qt; these components suffice.
  find_package(MPI REQUIRED COMPONENTS C)
  find_package(ParaView 5.11 REQUIRED COMPONENTS RemotingCore RemotingServerManager RemotingViews)
  paraview_plugin_scan(
    PLUGIN_FILES      "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
    PROVIDES_PLUGINS  obuffer_plugins
    ENABLE_BY_DEFAULT ON)
  paraview_plugin_build(
    PLUGINS ${obuffer_plugins}
    AUTOLOAD ${obuffer_plugins}
    TARGET obuffer_paraview_plugins
    PLUGINS_FILE_NAME "obuffer.paraview.plugins.xml"
    INSTALL_EXPORT OBufferParaViewPlugin
    CMAKE_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/obuffer-paraview"
    LIBRARY_SUBDIRECTORY "paraview-plugins")
  if (OBUFFER_BUILD_TESTING)
    enable_testing()
    add_subdirectory(Testing/ParaView)
  endif ()
  return()
endif ()

set(obuffer_vtk_components
  CommonCore CommonDataModel CommonExecutionModel CommonMath CommonSystem CommonTransforms
  FiltersCore FiltersGeneral FiltersSources FiltersPoints FiltersModeling
  IOCore IOGeometry IOPLY IOXML IOImage IOLegacy
  ImagingCore
  RenderingCore RenderingOpenGL2 RenderingVolume RenderingVolumeOpenGL2
  InteractionStyle TestingRendering
  WrappingPythonCore zlib)
find_package(VTK 9.1 REQUIRED COMPONENTS ${obuffer_vtk_components})

vtk_module_find_modules(obuffer_module_files "${CMAKE_CURRENT_SOURCE_DIR}")
list(FILTER obuffer_module_files EXCLUDE REGEX "/(Plugin|Testing|build[^/]*)/")
vtk_module_scan(
  MODULE_FILES        ${obuffer_module_files}
  REQUEST_MODULES     OBuffer::DataModel OBuffer::Filters OBuffer::IO OBuffer::Rendering
  PROVIDES_MODULES    obuffer_modules
  WANT_BY_DEFAULT     ON
  ENABLE_TESTS        OFF)
vtk_module_build(
  MODULES             ${obuffer_modules}
  INSTALL_EXPORT      OBuffer
  ARCHIVE_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/obuffer"
  CMAKE_DESTINATION   "${CMAKE_INSTALL_LIBDIR}/cmake/obuffer"
  VERSION             "${PROJECT_VERSION}"
  SOVERSION           "0")

# Python: the package `obuffer` in build/lib/python3/dist-packages/obuffer/.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
set(obuffer_python_destination "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages")
vtk_module_wrap_python(
  MODULES             ${obuffer_modules}
  TARGET              OBuffer::Python
  PYTHON_PACKAGE      "obuffer"
  MODULE_DESTINATION  "${obuffer_python_destination}"
  CMAKE_DESTINATION   "${CMAKE_INSTALL_LIBDIR}/cmake/obuffer"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  INSTALL_HEADERS     OFF
  BUILD_STATIC        OFF)
# VTK 9.1 writes no __init__.py for an external package: ours imports every wrapped module.
set(obuffer_python_init "")
foreach (module IN LISTS obuffer_modules)
  get_property(library_name TARGET "${module}" PROPERTY "OUTPUT_NAME")
  if (NOT library_name)
    string(REPLACE "::" "" library_name "${module}")
  endif ()
  string(APPEND obuffer_python_init "from .${library_name} import *\n")
endforeach ()
file(GENERATE
  OUTPUT "${CMAKE_BINARY_DIR}/${obuffer_python_destination}/obuffer/__init__.py"
  CONTENT "\"\"\"OBuffer: sample-based rendering with O-buffers (VTK modules).\"\"\"\n${obuffer_python_init}")
install(FILES "${CMAKE_BINARY_DIR}/${obuffer_python_destination}/obuffer/__init__.py"
  DESTINATION "${obuffer_python_destination}/obuffer")

# find_package(OBuffer) for installations (Examples/Cxx is such a consumer).
set(obuffer_vtk_dependencies "")
foreach (module IN LISTS obuffer_modules)
  get_property(deps GLOBAL PROPERTY "_vtk_module_${module}_depends")
  get_property(private GLOBAL PROPERTY "_vtk_module_${module}_private_depends")
  foreach (dep IN LISTS deps private)
    if (dep MATCHES "^VTK::(.*)$")
      list(APPEND obuffer_vtk_dependencies "${CMAKE_MATCH_1}")
    endif ()
  endforeach ()
endforeach ()
list(REMOVE_DUPLICATES obuffer_vtk_dependencies)
string(REPLACE ";" " " obuffer_vtk_dependencies "${obuffer_vtk_dependencies}")
configure_file(CMake/obuffer-config.cmake.in
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/obuffer/obuffer-config.cmake" @ONLY)
install(FILES "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/obuffer/obuffer-config.cmake"
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/obuffer")

if (OBUFFER_BUILD_TESTING)
  enable_testing()
  add_subdirectory(Testing)
endif ()
if (OBUFFER_BUILD_BENCHMARKS)
  add_subdirectory(Benchmarks)
endif ()
