# Files of the IO stage, appended to the module's lists (see ../CMakeLists.txt).
# INRFormat: the INRimage format without VTK (parsing, validation, reading, writing); the
# libFuzzer harness in Testing/Fuzz compiles it on its own.
# HDF5LabelImage: PlantSeg's HDF5 label images without VTK (listing, choosing, reading), on the
# HDF5 library that ParaView's VTK links (the VTK::hdf5 module, see README.md here).
list(APPEND classes IO/INRImageReader IO/INRImageWriter IO/HDF5LabelImageReader)
list(APPEND sources IO/INRFormat.cxx IO/HDF5LabelImage.cxx IO/LabelImageOutput.cxx)
list(APPEND private_headers IO/INRFormat.h IO/HDF5LabelImage.h IO/LabelImageOutput.h)
