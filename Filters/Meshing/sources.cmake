# Files of the Meshing stage, appended to the module's lists (see ../CMakeLists.txt).
