# One GoogleTest program per Test*.cxx file, linked to the module; TissueMeshTesting.{h,cxx} holds
# what several tests share (paths to data, small image and mesh builders).
find_package(GTest REQUIRED)
file(GLOB test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/Test*.cxx")
list(SORT test_sources)
add_library(TissueMeshTestSupport STATIC TissueMeshTesting.cxx)
target_link_libraries(TissueMeshTestSupport PUBLIC TissueMesh::Filters GTest::gtest VTK::CommonDataModel VTK::IOImage)
target_include_directories(TissueMeshTestSupport PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(TissueMeshTestSupport PUBLIC
  "TISSUEMESH_SHARED_DATA=\"${TISSUEMESH_SHARED_DATA}\""
  "TISSUEMESH_SAMPLE_DATA=\"${TISSUEMESH_SAMPLE_DATA}\"")
foreach (source IN LISTS test_sources)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} "${source}")
  target_link_libraries(${name} PRIVATE TissueMeshTestSupport GTest::gtest_main)
  add_test(NAME Cxx.${name} COMMAND ${name})
  set_tests_properties(Cxx.${name} PROPERTIES
    ENVIRONMENT "${tissuemesh_cxx_test_env}"
    SKIP_RETURN_CODE ${TISSUEMESH_SKIP_CODE}
    TIMEOUT 900)
endforeach ()
