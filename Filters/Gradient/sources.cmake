# Files of the Gradient stage, appended to the module's lists (see ../CMakeLists.txt).
# LabelGradientFilter is the VTK class; PseudoGradient runs the stage without VTK, on the kernels
# below (plain C++ on raw arrays).
list(APPEND classes Gradient/LabelGradientFilter)
list(APPEND sources
  Gradient/LabelBall.cxx
  Gradient/LabelCount.cxx
  Gradient/LabelPieces.cxx
  Gradient/SeparableGaussian.cxx
  Gradient/PhysicalGradient.cxx
  Gradient/CornerWindows.cxx
  Gradient/CornerRefinement.cxx
  Gradient/JunctionLinesPolyData.cxx
  Gradient/PseudoGradient.cxx)
list(APPEND private_headers
  Gradient/LabelBall.h
  Gradient/LabelCount.h
  Gradient/LabelPieces.h
  Gradient/SeparableGaussian.h
  Gradient/PhysicalGradient.h
  Gradient/CornerWindows.h
  Gradient/CornerRefinement.h
  Gradient/UniformRuns.h
  Gradient/JunctionLinesPolyData.h
  Gradient/PseudoGradient.h)
