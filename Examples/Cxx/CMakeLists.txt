# A program outside the OBuffer tree that uses an installed OBuffer through find_package:
#   cmake --install build --prefix /opt/obuffer
#   cmake -S Examples/Cxx -B /tmp/example -DCMAKE_PREFIX_PATH=/opt/obuffer && cmake --build /tmp/example
cmake_minimum_required(VERSION 3.16)
project(OBufferExample LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(OBuffer REQUIRED CONFIG)
find_package(VTK 9.1 REQUIRED COMPONENTS IOPLY)
add_executable(PointCloudToOBuffer PointCloudToOBuffer.cxx)
target_link_libraries(PointCloudToOBuffer PRIVATE OBuffer::Filters OBuffer::IO VTK::IOPLY)
vtk_module_autoinit(TARGETS PointCloudToOBuffer MODULES OBuffer::Filters OBuffer::IO VTK::IOPLY)
