# Benchmark programs (not tests): one executable per Bench*.cxx, linked to the module and to the
# tests' support library (where the data is). They read the real meristem from
# TISSUEMESH_SHARED_DATA and print timings, memory and a ratio against a
# VTK yardstick measured in the same run.
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/Bench*.cxx")
list(SORT bench_sources)
foreach (source IN LISTS bench_sources)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} "${source}" Measure.cxx)
  target_link_libraries(${name} PRIVATE TissueMesh::Filters TissueMeshTestSupport VTK::CommonCore VTK::CommonDataModel
    VTK::CommonSystem VTK::IOImage VTK::ImagingGeneral VTK::FiltersCore VTK::FiltersGeneral)
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
endforeach ()

# The mesh stage's floor: plain CGAL Mesh_3 reading and meshing an INR image (benchmark_pipeline.py
# runs it beside the tissuemesh command).
find_package(CGAL QUIET COMPONENTS ImageIO)
if (TARGET CGAL::CGAL_ImageIO)
  add_executable(RawMesh3 RawMesh3.cxx)
  target_link_libraries(RawMesh3 PRIVATE CGAL::CGAL CGAL::CGAL_ImageIO)
endif ()
