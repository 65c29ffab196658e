"""TissueMesh's Python side: the command-line pipeline and the quality report.

The filters themselves are C++ (the TissueMesh ParaView plugin); this package drives them from
pvpython and draws the quality spider chart with matplotlib.
"""
