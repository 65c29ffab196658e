# Files of the Sources stage, appended to the module's lists (see ../CMakeLists.txt).
# SyntheticTissueSource: the VTK source; SyntheticTissue: its VTK-free generator (CGAL inside).
list(APPEND classes Sources/SyntheticTissueSource)
list(APPEND sources Sources/SyntheticTissue.cxx)
list(APPEND private_headers Sources/SyntheticTissue.h)
