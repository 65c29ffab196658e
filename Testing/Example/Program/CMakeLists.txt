# A stand-alone program using TissueMesh without ParaView's GUI:
#   cmake -S . -B build -DTissueMesh_DIR=<prefix>/lib/cmake/TissueMesh
cmake_minimum_required(VERSION 3.16)
project(TissueCells LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(TissueMesh REQUIRED)
add_executable(tissue_cells tissue_cells.cxx)
target_link_libraries(tissue_cells PRIVATE TissueMesh::Filters)
