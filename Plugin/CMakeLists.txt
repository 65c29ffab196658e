# The ParaView plugin: one server-manager XML file per stage (XML/*.xml) describes the
# proxies of the TissueMesh::Filters classes; all of them sit in the "TissueMesh" category.
file(GLOB tissuemesh_xml CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/XML/*.xml")
list(SORT tissuemesh_xml)

paraview_add_plugin(TissueMesh
  VERSION "${PROJECT_VERSION}"
  MODULES TissueMesh::Filters
  SERVER_MANAGER_XML ${tissuemesh_xml})

# The installed paraview and pvpython load every plugin found in <their folder>/plugins/<Name>/
# at start-up. Linking our installed plugin folder there makes the filters available without
# PV_PLUGIN_PATH or a LoadPlugin call.
find_program(TISSUEMESH_PVPYTHON NAMES pvpython HINTS "${ParaView_PREFIX_PATH}/bin")
if (TISSUEMESH_PVPYTHON)
  get_filename_component(pv_bin_dir "${TISSUEMESH_PVPYTHON}" DIRECTORY)
  set(default_autoload_dir "${pv_bin_dir}/plugins")
else ()
  set(default_autoload_dir "${ParaView_PREFIX_PATH}/bin/plugins")
endif ()
set(TISSUEMESH_PARAVIEW_AUTOLOAD_DIR "${default_autoload_dir}" CACHE PATH
  "Folder from which the installed ParaView loads plugins at start-up (empty: do not link)")
if (TISSUEMESH_PARAVIEW_AUTOLOAD_DIR)
  # Only an install into the configured prefix is linked: a staged (DESTDIR) or relocated
  # install must not touch the system's ParaView.
  set(plugin_subdir
    "${CMAKE_INSTALL_LIBDIR}/paraview-${ParaView_VERSION_MAJOR}.${ParaView_VERSION_MINOR}/plugins/TissueMesh")
  install(CODE "
    set(target \"\${CMAKE_INSTALL_PREFIX}/${plugin_subdir}\")
    set(link \"${TISSUEMESH_PARAVIEW_AUTOLOAD_DIR}/TissueMesh\")
    if (NOT \"\$ENV{DESTDIR}\" STREQUAL \"\" OR NOT \"\${CMAKE_INSTALL_PREFIX}\" STREQUAL \"${CMAKE_INSTALL_PREFIX}\")
      message(STATUS \"Not linking the plugin into ParaView's auto-load folder (staged or relocated install); use PV_PLUGIN_PATH=\${target}\")
    else ()
      file(MAKE_DIRECTORY \"${TISSUEMESH_PARAVIEW_AUTOLOAD_DIR}\")
      file(REMOVE \"\${link}\")
      message(STATUS \"Linking: \${link} -> \${target}\")
      file(CREATE_LINK \"\${target}\" \"\${link}\" SYMBOLIC)
    endif ()")
endif ()

# The Python side (command-line pipeline, quality report) and the `tissuemesh` command.
# Debian's python3 reads <prefix>/lib/python3/dist-packages for /usr and
# <prefix>/lib/python3.X/dist-packages for other prefixes.
if (CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(default_python_dir "lib/python3/dist-packages")
else ()
  set(default_python_dir "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages")
endif ()
set(TISSUEMESH_PYTHON_INSTALL_DIR "${default_python_dir}" CACHE STRING
  "Folder (relative to the prefix) for the tissuemesh Python package")
install(DIRECTORY Python/tissuemesh DESTINATION "${TISSUEMESH_PYTHON_INSTALL_DIR}"
  PATTERN "__pycache__" EXCLUDE)
install(PROGRAMS Python/tissuemesh-command DESTINATION "${CMAKE_INSTALL_BINDIR}" RENAME tissuemesh)

# In the build tree, bin/tissuemesh runs the command from the sources with the built plugin.
file(GENERATE OUTPUT "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}/tissuemesh"
  CONTENT "#!/bin/sh
# tissuemesh from the build tree: the sources' Python package and the built plugin.
export TISSUEMESH_PLUGIN=\"\${TISSUEMESH_PLUGIN:-$<TARGET_FILE:TissueMesh>}\"
export PYTHONPATH=\"${CMAKE_CURRENT_SOURCE_DIR}/Python\${PYTHONPATH:+:\$PYTHONPATH}\"
exec \"${TISSUEMESH_PVPYTHON}\" \"${CMAKE_CURRENT_SOURCE_DIR}/Python/tissuemesh-command\" \"\$@\"
"
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
