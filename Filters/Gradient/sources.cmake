# Files of the Gradient stage, appended to the module's lists (see ../CMakeLists.txt).
