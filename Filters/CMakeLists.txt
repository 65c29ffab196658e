# One VTK module, TissueMesh::Filters. Each stage lives in its own folder, with a
# sources.cmake that appends its VTK classes (public, wrapped for ParaView) and its
# VTK-free algorithm files (private) to the lists below.
set(classes)          # VTK classes: Folder/Name -> Folder/Name.h + Folder/Name.cxx
set(sources)          # private .cxx files (algorithm code without VTK types)
set(headers)          # public .h files without a VTK class (installed, not wrapped)
set(private_headers)  # private .h files

foreach (stage IN ITEMS Core IO Sources Gradient Meshing Optimization Quality)
  include("${CMAKE_CURRENT_SOURCE_DIR}/${stage}/sources.cmake")
endforeach ()

# Eigen: ParaView ships a FindEigen3.cmake that shadows Eigen's own config; ask for the config.
vtk_module_find_package(PRIVATE CONFIG_MODE PACKAGE Eigen3)
vtk_module_find_package(PRIVATE PACKAGE CGAL)
# TBB is optional: with it, CGAL meshes in parallel.
find_package(TBB QUIET)

vtk_module_add_module(TissueMesh::Filters
  CLASSES ${classes}
  SOURCES ${sources}
  NOWRAP_HEADERS ${headers}
  PRIVATE_HEADERS ${private_headers})

foreach (stage IN ITEMS Core IO Sources Gradient Meshing Optimization Quality)
  vtk_module_include(TissueMesh::Filters PUBLIC
    "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${stage}>")
endforeach ()
vtk_module_include(TissueMesh::Filters PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/Quality")
add_dependencies(Filters TissueMeshVersion)
vtk_module_link(TissueMesh::Filters PRIVATE Eigen3::Eigen CGAL::CGAL)
if (TBB_FOUND)
  vtk_module_link(TissueMesh::Filters PRIVATE TBB::tbb TBB::tbbmalloc)  # CGAL Mesh_3 uses tbb::scalable_allocator
  vtk_module_definitions(TissueMesh::Filters PRIVATE CGAL_LINKED_WITH_TBB)
endif ()
