# The ParaView plugin: one server-manager XML file per stage (XML/*.xml) describes the
# proxies of the TissueMesh::Filters classes; all of them sit in the "TissueMesh" category.
file(GLOB tissuemesh_xml CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/XML/*.xml")
list(SORT tissuemesh_xml)

paraview_add_plugin(TissueMesh
  VERSION "${PROJECT_VERSION}"
  MODULES TissueMesh::Filters
  SERVER_MANAGER_XML ${tissuemesh_xml})

# The installed plugin is loaded the way ParaView documents: PV_PLUGIN_PATH=<prefix>/lib/
# paraview-X.Y/plugins/TissueMesh, or PV_PLUGIN_CONFIG_FILE=<prefix>/lib/paraview-X.Y/plugins/
# tissuemesh.plugins.xml (which autoloads it). The install writes nothing into ParaView's own
# folders unless asked: TISSUEMESH_PARAVIEW_BIN_DIR names the folder of the installed paraview
# and pvpython, which load every plugin of <that folder>/plugins/<Name>/ at start-up and list the
# macros of <that folder>/Macros; the install then links the plugin folder and the macros there.
# The build tree's `tissuemesh` runs the Python command with this pvpython.
find_program(TISSUEMESH_PVPYTHON NAMES pvpython HINTS "${ParaView_PREFIX_PATH}/bin" REQUIRED)
set(TISSUEMESH_PARAVIEW_BIN_DIR "" CACHE PATH
  "Folder of the installed paraview and pvpython into whose plugins/ and Macros/ folders the install links the plugin and the macros (empty, the default: link nothing; use PV_PLUGIN_PATH)")
if (TISSUEMESH_PARAVIEW_BIN_DIR)
  # Only an install into the configured prefix is linked: a staged (DESTDIR) or relocated
  # install must not touch the system's ParaView.
  set(plugin_subdir
    "${CMAKE_INSTALL_LIBDIR}/paraview-${ParaView_VERSION_MAJOR}.${ParaView_VERSION_MINOR}/plugins/TissueMesh")
  set(macro_file "${CMAKE_INSTALL_DATADIR}/tissuemesh/Macros/TissueMesh pipeline.py")
  set(export_macro_file "${CMAKE_INSTALL_DATADIR}/tissuemesh/Macros/TissueMesh export.py")
  install(CODE "
    if (NOT \"\$ENV{DESTDIR}\" STREQUAL \"\" OR NOT \"\${CMAKE_INSTALL_PREFIX}\" STREQUAL \"${CMAKE_INSTALL_PREFIX}\")
      message(STATUS \"Staged or relocated install: not linking into ${TISSUEMESH_PARAVIEW_BIN_DIR}; load the plugin with PV_PLUGIN_PATH=\${CMAKE_INSTALL_PREFIX}/${plugin_subdir}\")
    else ()
      foreach (pair \"plugins/TissueMesh|${plugin_subdir}\" \"Macros/TissueMesh pipeline.py|${macro_file}\" \"Macros/TissueMesh export.py|${export_macro_file}\")
        string(REPLACE \"|\" \";\" pair \"\${pair}\")
        list(GET pair 0 link)
        list(GET pair 1 target)
        set(link \"${TISSUEMESH_PARAVIEW_BIN_DIR}/\${link}\")
        get_filename_component(folder \"\${link}\" DIRECTORY)
        file(MAKE_DIRECTORY \"\${folder}\")
        if (IS_SYMLINK \"\${link}\")
          file(REMOVE \"\${link}\")
        elseif (EXISTS \"\${link}\")
          message(FATAL_ERROR \"\${link} exists and is not a link: it is left as it is, and nothing is linked\")
        endif ()
        message(STATUS \"Linking: \${link} -> ${CMAKE_INSTALL_PREFIX}/\${target}\")
        file(CREATE_LINK \"${CMAKE_INSTALL_PREFIX}/\${target}\" \"\${link}\" SYMBOLIC)
      endforeach ()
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

# The GUI's one-action pipeline: a macro (Macros menu) that knows where the package lives.
set(TISSUEMESH_PYTHON_FULL_DIR "${CMAKE_INSTALL_PREFIX}/${TISSUEMESH_PYTHON_INSTALL_DIR}")
# The exports with the cell labels kept: a macro too (Debian's ParaView 5.11 cannot load Python
# writer plugins, see the macro).
foreach (macro IN ITEMS "TissueMesh pipeline" "TissueMesh export")
  configure_file("Macros/${macro}.py.in" "${CMAKE_CURRENT_BINARY_DIR}/Macros/${macro}.py" @ONLY)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/Macros/${macro}.py"
    DESTINATION "${CMAKE_INSTALL_DATADIR}/tissuemesh/Macros")
endforeach ()
install(PROGRAMS Python/tissuemesh-command DESTINATION "${CMAKE_INSTALL_BINDIR}" RENAME tissuemesh)

# In the build tree, bin/tissuemesh runs the command from the sources with the built plugin;
# started by an MPI launcher with several processes, it runs under pvbatch --symmetric (pvpython
# refuses to run on more than one process), so that `mpiexec -n N bin/tissuemesh ...` spreads a
# series over the ranks. One process needs no MPI: `pvpython --no-mpi` starts twice as fast.
# Either way malloc uses transparent huge pages, as the installed command's shebang asks
# (Documentation/design.md, "The command's process").
find_program(TISSUEMESH_PVBATCH NAMES pvbatch HINTS "${ParaView_PREFIX_PATH}/bin")
file(GENERATE OUTPUT "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}/tissuemesh"
  CONTENT "#!/bin/sh
# tissuemesh from the build tree: the sources' Python package and the built plugin.
export TISSUEMESH_PLUGIN=\"\${TISSUEMESH_PLUGIN:-$<TARGET_FILE:TissueMesh>}\"
export PYTHONPATH=\"${CMAKE_CURRENT_SOURCE_DIR}/Python\${PYTHONPATH:+:\$PYTHONPATH}\"
export GLIBC_TUNABLES=\"glibc.malloc.hugetlb=1\${GLIBC_TUNABLES:+:\$GLIBC_TUNABLES}\"
processes=\"\${OMPI_COMM_WORLD_SIZE:-\${PMI_SIZE:-\${SLURM_STEP_NUM_TASKS:-1}}}\"
if [ \"\$processes\" -gt 1 ] 2>/dev/null; then
  exec \"${TISSUEMESH_PVBATCH}\" --symmetric \"${CMAKE_CURRENT_SOURCE_DIR}/Python/tissuemesh-command\" \"\$@\"
fi
exec \"${TISSUEMESH_PVPYTHON}\" --no-mpi \"${CMAKE_CURRENT_SOURCE_DIR}/Python/tissuemesh-command\" \"\$@\"
"
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
