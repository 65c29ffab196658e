# Runs inside the ParaView GUI (paraview --script=...): the "TissueMesh pipeline" macro on the
# real 114-cell crop, 20 times in one session, as a user runs it again and again. After each run
# every cell of at least MinimumCellVoxels (8) voxels must be meshed: only the crop's three
# fragments of 1, 1 and 2 voxels may be missing. Writes "passed", or one line per failed run, to
# TISSUEMESH_GUI_RESULT.
import os

import paraview.simple as simple
from paraview import servermanager
from paraview.simple import *  # noqa: F401,F403

# Into paraview.simple's own namespace, as the GUI's plugin manager loads it: the macro finds
# the filters there.
LoadPlugin(os.environ["TISSUEMESH_PLUGIN"], remote=False)
# The macro's last call places its spider chart in the layout, and in a scripted GUI session
# that call does not return: the repeated runs keep the chart's view out of the layout.
simple.AssignViewToLayout = lambda *args, **kwargs: None

FRAGMENTS = {74, 78, 86}
RUNS = 20
macro = os.environ["TISSUEMESH_MACRO"]
with open(macro) as f:
    code = compile(f.read(), macro, "exec")


def missing_labels():
    mesh = servermanager.Fetch(FindSource("Initial mesh"), idx=0)
    array = mesh.GetFieldData().GetArray("MissingLabels")
    if array is None:
        return None
    return {int(array.GetTuple1(i)) for i in range(array.GetNumberOfTuples())}


def clear_session():
    """Every source (consumers first) and every view the macro added."""
    render = GetRenderViews()[0]
    for view in GetViews():
        if view != render:
            Delete(view)
    for key in sorted(GetSources(), key=lambda k: int(k[1]), reverse=True):
        Delete(GetSources()[key])


failures = []
for run in range(RUNS):
    try:
        image = OpenDataFile(os.environ["TISSUEMESH_CROP"])
        SetActiveSource(image)
        exec(code, {"__name__": "__main__"})
        missing = missing_labels()
        if missing != FRAGMENTS:
            failures.append("run %d: missing labels %s, expected %s" %
                            (run + 1, sorted(missing or []), sorted(FRAGMENTS)))
    except Exception as error:  # a failed run is reported, the next one still tried
        failures.append("run %d: %s" % (run + 1, error))
    clear_session()

with open(os.environ["TISSUEMESH_GUI_RESULT"], "w") as f:
    f.write("\n".join(failures) + "\n" if failures else "passed: %d runs\n" % RUNS)
