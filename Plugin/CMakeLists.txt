# The ParaView 5.11 plugin `OBuffer`: the same modules as the VTK build (DataModel, Filters, IO,
# Rendering), built here against ParaView's own VTK (libraries *-pv5.11.so), client-server
# wrapped, plus the representation module of this folder (Representation/: "O-Buffer Splats",
# which needs ParaView::RemotingViews and exists only here), with the server-manager XML of the
# repository's top level (plugin.xml). Laid out as ParaView's Examples/Plugins/ElevationFilter
# and Plugins/StreamLinesRepresentation; the top-level CMakeLists.txt scans this folder with
# paraview_plugin_scan and builds it with paraview_plugin_build.
paraview_add_plugin(OBuffer
  REQUIRED_ON_SERVER
  VERSION "${PROJECT_VERSION}"
  MODULES
    OBuffer::DataModel
    OBuffer::Filters
    OBuffer::IO
    OBuffer::Rendering
    OBuffer::ParaViewRepresentation
  MODULE_FILES
    "${obuffer_source_dir}/DataModel/vtk.module"
    "${obuffer_source_dir}/Filters/vtk.module"
    "${obuffer_source_dir}/IO/vtk.module"
    "${obuffer_source_dir}/Rendering/vtk.module"
    "${CMAKE_CURRENT_SOURCE_DIR}/Representation/vtk.module"
  SERVER_MANAGER_XML
    "${obuffer_source_dir}/plugin.xml")
