# Files of the Optimization stage, appended to the module's lists (see ../CMakeLists.txt).
