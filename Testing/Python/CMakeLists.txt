# One CTest test per test_*.py, run by pvpython with the plugin loaded from the build tree
# (tmtest.py finds it through TISSUEMESH_PLUGIN).
file(GLOB test_scripts CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.py")
list(SORT test_scripts)
foreach (script IN LISTS test_scripts)
  get_filename_component(name "${script}" NAME_WE)
  add_test(NAME Python.${name} COMMAND "${PVPYTHON_EXECUTABLE}" --force-offscreen-rendering "${script}")
  set_tests_properties(Python.${name} PROPERTIES
    ENVIRONMENT "${tissuemesh_test_env}"
    SKIP_RETURN_CODE ${TISSUEMESH_SKIP_CODE}
    TIMEOUT 900)
  tissuemesh_sanitizer_reports(Python.${name})
endforeach ()
