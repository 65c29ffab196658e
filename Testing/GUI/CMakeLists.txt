# The real ParaView GUI under a virtual display: loads the plugin, shows the synthetic tissue
# coloured by label and saves a screenshot that the test checks is not blank; and runs the
# pipeline macro 20 times on the real crop, checking that no cell is lost.
if (PARAVIEW_EXECUTABLE AND XVFB_RUN_EXECUTABLE)
  add_test(NAME GUI.ShowSyntheticTissue
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/run-gui-test.sh" "${PARAVIEW_EXECUTABLE}"
      "${PVPYTHON_EXECUTABLE}" "${CMAKE_CURRENT_BINARY_DIR}/ShowSyntheticTissue.png")
  set_tests_properties(GUI.ShowSyntheticTissue PROPERTIES
    ENVIRONMENT "${tissuemesh_test_env}"
    SKIP_RETURN_CODE ${TISSUEMESH_SKIP_CODE}
    TIMEOUT 300
    RUN_SERIAL ON)
  tissuemesh_sanitizer_reports(GUI.ShowSyntheticTissue)
  add_test(NAME GUI.RepeatPipelineMacro
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/run-gui-repeat-test.sh" "${PARAVIEW_EXECUTABLE}"
      "${CMAKE_BINARY_DIR}/Plugin/Macros/TissueMesh pipeline.py"
      "${TISSUEMESH_SHARED_DATA}/sam-crop-114cells.mha")
  set_tests_properties(GUI.RepeatPipelineMacro PROPERTIES
    ENVIRONMENT "${tissuemesh_test_env}"
    SKIP_RETURN_CODE ${TISSUEMESH_SKIP_CODE}
    TIMEOUT 1000
    RUN_SERIAL ON)
else ()
  message(STATUS "paraview or xvfb-run not found: the GUI test is not registered")
endif ()
