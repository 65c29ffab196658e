# A separate C++ program that uses the installed module through find_package(TissueMesh), as a
# user's own VTK program would: install into a scratch prefix, configure, build, run.
set(prefix "${CMAKE_CURRENT_BINARY_DIR}/prefix")
set(program_build "${CMAKE_CURRENT_BINARY_DIR}/program-build")
add_test(NAME Example.Install
  COMMAND "${CMAKE_COMMAND}" --install "${CMAKE_BINARY_DIR}" --prefix "${prefix}")
add_test(NAME Example.Configure
  COMMAND "${CMAKE_COMMAND}" -S "${CMAKE_CURRENT_SOURCE_DIR}/Program" -B "${program_build}"
    -G "${CMAKE_GENERATOR}" -DCMAKE_BUILD_TYPE=Release
    "-DTissueMesh_DIR=${prefix}/${CMAKE_INSTALL_LIBDIR}/cmake/TissueMesh"
    "-DParaView_DIR=${ParaView_DIR}" "-DPython3_EXECUTABLE=${Python3_EXECUTABLE}")
add_test(NAME Example.Build COMMAND "${CMAKE_COMMAND}" --build "${program_build}")
add_test(NAME Example.Run
  COMMAND "${program_build}/tissue_cells" "${TISSUEMESH_SAMPLE_DATA}/synthetic-meristem.inr.gz")
set_tests_properties(Example.Install PROPERTIES FIXTURES_SETUP example_installed)
set_tests_properties(Example.Configure PROPERTIES
  FIXTURES_REQUIRED example_installed FIXTURES_SETUP example_configured)
set_tests_properties(Example.Build PROPERTIES
  FIXTURES_REQUIRED example_configured FIXTURES_SETUP example_built TIMEOUT 600)
set_tests_properties(Example.Run PROPERTIES
  FIXTURES_REQUIRED example_built PASS_REGULAR_EXPRESSION "every cell meshed" TIMEOUT 300)
