# Files of the Quality stage, appended to the module's lists (see ../CMakeLists.txt).
