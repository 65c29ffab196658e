# Files of the Sources stage, appended to the module's lists (see ../CMakeLists.txt).
