# Files of the IO stage, appended to the module's lists (see ../CMakeLists.txt).
