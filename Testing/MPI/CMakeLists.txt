# The pipeline in ParaView's data-parallel mode: pvbatch under mpiexec with 2 ranks. Open MPI
# refuses to start as root unless told (CI runs as root): the two variables allow it.
find_program(PVBATCH_EXECUTABLE NAMES pvbatch HINTS "${ParaView_PREFIX_PATH}/bin")
find_program(MPIEXEC_LAUNCHER NAMES mpiexec mpirun)
if (PVBATCH_EXECUTABLE AND MPIEXEC_LAUNCHER)
  add_test(NAME MPI.parallel_pipeline
    COMMAND "${MPIEXEC_LAUNCHER}" -n 2 "${PVBATCH_EXECUTABLE}"
      "${CMAKE_CURRENT_SOURCE_DIR}/parallel_pipeline.py")
  set_tests_properties(MPI.parallel_pipeline PROPERTIES
    ENVIRONMENT "${tissuemesh_test_env};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1"
    FAIL_REGULAR_EXPRESSION "ERR\\||returned failure|Traceback"
    SKIP_RETURN_CODE ${TISSUEMESH_SKIP_CODE}
    TIMEOUT 900)
  tissuemesh_sanitizer_reports(MPI.parallel_pipeline)
else ()
  message(STATUS "pvbatch or mpiexec not found: the MPI test is not registered")
endif ()
