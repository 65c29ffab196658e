# The ParaView plugin: one server-manager XML file per stage (XML/*.xml) describes the
# proxies of the TissueMesh::Filters classes; all of them sit in the "TissueMesh" category.
file(GLOB tissuemesh_xml CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/XML/*.xml")
list(SORT tissuemesh_xml)

paraview_add_plugin(TissueMesh
  VERSION "${PROJECT_VERSION}"
  MODULES TissueMesh::Filters
  SERVER_MANAGER_XML ${tissuemesh_xml})
