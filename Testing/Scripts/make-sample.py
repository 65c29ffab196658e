"""Makes the bundled sample, Data/synthetic-meristem.inr.gz, with SyntheticTissueSource.

    pvpython Testing/Scripts/make-sample.py [PLUGIN.so]

100 convex cells in 3 layers under a dome, about 20 voxels across, exterior label 1: a small
shoot apical meristem whose exact cell volumes and corners the source knows (re-create them with
the same parameters to compare against).
"""
import os
import sys

from paraview.simple import LoadPlugin, OutputPort, SaveData
import paraview.simple as simple

PARAMETERS = dict(NumberOfCells=100, CellSize=20, NumberOfLayers=3, Spacing=[1, 1, 1],
                  RandomSeed=1)

plugin = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("TISSUEMESH_PLUGIN")
if not hasattr(simple, "SyntheticTissueSource"):
    LoadPlugin(plugin, remote=False, ns=vars(simple))
root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
source = simple.SyntheticTissueSource(**PARAMETERS)
path = os.path.join(root, "Data", "synthetic-meristem.inr.gz")
SaveData(path, proxy=OutputPort(source, 0))
print("wrote %s (%d bytes) with %s" % (path, os.path.getsize(path), PARAMETERS))
