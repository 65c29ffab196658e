# The real ParaView GUI under a virtual display: loads the plugin, shows the synthetic tissue
# coloured by label and saves a screenshot that the test checks is not blank.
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
else ()
  message(STATUS "paraview or xvfb-run not found: the GUI test is not registered")
endif ()
