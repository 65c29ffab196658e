# Shared, VTK-free code: the topology of a tissue mesh (cells, interfaces, junctions, corners).
list(APPEND sources Core/TissueTopology.cxx)
list(APPEND private_headers Core/TissueTopology.h)
