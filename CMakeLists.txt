cmake_minimum_required(VERSION 3.16)
# C is required: ParaView's package configuration looks for MPI's C component.
project(TissueMesh VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()

# A plugin must be a shared library for LoadPlugin to open it.
option(BUILD_SHARED_LIBS "Build shared libraries" ON)
option(BUILD_TESTING "Build the tests" ON)
option(TISSUEMESH_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(TISSUEMESH_BUILD_FUZZERS "Build the libFuzzer harnesses (needs clang)" ON)
# AddressSanitizer and UndefinedBehaviorSanitizer (with float-to-integer overflow) on the
# project's own code and the CGAL code it instantiates, for a second test configuration
# (Testing/Scripts/run-sanitized-tests.sh). Every finding ends the process, except a load of an
# invalid enum value: that check stays recoverable so that the suppressions file can silence a
# known one inside CGAL; CTest's environment (UBSAN_OPTIONS=halt_on_error=1) makes it fatal too.
# -O1 -g: the speed the sanitizers are meant for, and file and line in every report.
option(TISSUEMESH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if (TISSUEMESH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow
    -fno-sanitize-recover=all -fsanitize-recover=enum -fno-omit-frame-pointer -O1 -g)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif ()

find_package(ParaView REQUIRED)

include(GNUInstallDirs)
# The installed plugin finds the module library relative to itself (lib/paraview-X.Y/plugins/
# TissueMesh -> lib), or by absolute path when it is loaded through ParaView's auto-load link.
set(CMAKE_INSTALL_RPATH "\$ORIGIN/../../..;${CMAKE_INSTALL_FULL_LIBDIR}")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")

if (BUILD_TESTING)
  include(CTest)
endif ()

# The VTK module with every filter, reader and source.
vtk_module_scan(
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Filters/vtk.module"
  REQUEST_MODULES TissueMesh::Filters
  PROVIDES_MODULES tissuemesh_modules
  ENABLE_TESTS OFF)
vtk_module_build(
  MODULES ${tissuemesh_modules}
  INSTALL_EXPORT TissueMesh
  CMAKE_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/TissueMesh"
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/TissueMesh"
  VERSION "${PROJECT_VERSION}")

# The ParaView plugin: proxies for the module's classes, the pvpython command line and macros.
paraview_plugin_scan(
  PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
  ENABLE_BY_DEFAULT ON
  PROVIDES_PLUGINS tissuemesh_plugins)
paraview_plugin_build(
  PLUGINS ${tissuemesh_plugins}
  TARGET TissueMeshPlugins
  INSTALL_EXPORT TissueMeshPlugins
  CMAKE_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/TissueMesh"
  LIBRARY_SUBDIRECTORY "paraview-${ParaView_VERSION_MAJOR}.${ParaView_VERSION_MINOR}/plugins"
  PLUGINS_FILE_NAME "tissuemesh.plugins.xml"
  AUTOLOAD ${tissuemesh_plugins}
  ADD_INSTALL_RPATHS OFF)

# A package file so that another CMake project can find_package(TissueMesh).
include(CMakePackageConfigHelpers)
configure_package_config_file(
  "${CMAKE_CURRENT_SOURCE_DIR}/Filters/TissueMeshConfig.cmake.in"
  "${CMAKE_BINARY_DIR}/TissueMeshConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/TissueMesh")
write_basic_package_version_file("${CMAKE_BINARY_DIR}/TissueMeshConfigVersion.cmake"
  COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_BINARY_DIR}/TissueMeshConfig.cmake" "${CMAKE_BINARY_DIR}/TissueMeshConfigVersion.cmake"
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/TissueMesh")

if (BUILD_TESTING)
  add_subdirectory(Testing)
endif ()
