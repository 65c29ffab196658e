# Files of the IO stage, appended to the module's lists (see ../CMakeLists.txt).
# INRFormat: the INRimage format without VTK (parsing, validation, reading, writing); the
# libFuzzer harness in Testing/Fuzz compiles it on its own.
list(APPEND classes IO/INRImageReader IO/INRImageWriter)
list(APPEND sources IO/INRFormat.cxx)
list(APPEND private_headers IO/INRFormat.h)
