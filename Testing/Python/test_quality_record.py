"""What the `tissuemesh` command records beside its numbers (bundled sample): quality.json holds
the parameters, the thread count, the library version, the spurious, folded and box corners and
the refinement rounds; quality.json and quality.csv hold the image references; the summary line
says how many surface corners are spurious and whether refinement rounds ran."""
import csv
import json
import math
import os
import shutil
import subprocess
import tempfile

import tmtest
from tmtest import check

COMMAND = os.path.join(os.environ["TISSUEMESH_BINARY_DIR"], "bin", "tissuemesh")
sample = tmtest.sample_data("synthetic-meristem.inr.gz")
out = os.path.join(tempfile.mkdtemp(prefix="tm_record_"), "run")
proc = subprocess.run([COMMAND, sample, "-o", out, "--iterations", "3", "--threads", "2",
                       "--random-seed", "5"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                      text=True, timeout=600)
print(proc.stdout)
check(proc.returncode == 0, "tissuemesh failed: %s" % proc.stderr)

doc = json.load(open(os.path.join(out, "quality.json")))
for key in ("input", "parameters", "threads", "threads_used", "version", "surface_corners",
            "refinement", "criteria"):
    check(key in doc, "quality.json has %s (keys %s)" % (key, sorted(doc)))
check(doc["parameters"]["iterations"] == 3 and doc["parameters"]["random_seed"] == 5,
      "the run's own parameters: %r" % doc["parameters"])
check(doc["threads"] == 2 and doc["threads_used"] == 2, "threads %r / %r" % (
    doc["threads"], doc["threads_used"]))
check(doc["version"].startswith("0.") and doc["version"] != "unknown",
      "library version %r" % doc["version"])
# The version names a commit of this repository (the build's, as git describe saw it).
source = os.environ.get("TISSUEMESH_SOURCE_DIR", ".")
if subprocess.run(["git", "rev-parse"], cwd=source, stderr=subprocess.DEVNULL).returncode == 0:
    named = doc["version"].replace("-dirty", "").split("-")[-1]
    named = named[1:] if named.startswith("g") and len(named) > 7 else named
    known = subprocess.run(["git", "cat-file", "-e", named + "^{commit}"], cwd=source,
                           stderr=subprocess.DEVNULL).returncode == 0
    check(known, "version %r names a commit of the repository (%r)" % (doc["version"], named))
for mesh in ("initial", "optimised"):
    corners = doc["surface_corners"][mesh]
    check(all(isinstance(corners[k], int) and corners[k] >= 0
              for k in ("spurious", "folded", "image_box")), "%s corners %r" % (mesh, corners))
rows = {row["criterion"]: row for row in doc["criteria"]}
check(rows["Interest point preservation"]["image_reference"] == 1.0, "corner reference 1")
check(0.0 < rows["Cell convexity"]["image_reference"] <= 1.0, "voxel convexity reference")
check(rows["Mesh lightness"]["image_reference"] is None, "no lightness reference")
spurious = doc["surface_corners"]["optimised"]["spurious"]
check("%d spurious corners" % spurious in rows["Surface arrangement"]["note"],
      "the arrangement note counts the spurious corners: %r" % rows["Surface arrangement"]["note"])

with open(os.path.join(out, "quality.csv")) as f:
    table = list(csv.reader(f))
check(table[0] == ["Criterion", "Initial", "Optimised", "Target", "ImageReference"],
      "csv header %r" % table[0])
convexity = next(r for r in table if r[0] == "Cell convexity")
check(math.isclose(float(convexity[4]), rows["Cell convexity"]["image_reference"]),
      "csv and json give the same reference")

summary = next(line for line in proc.stdout.splitlines() if line.startswith("[5/6]"))
check("%d spurious" % spurious in summary, "summary says the spurious corners: %r" % summary)
sizes = doc["refinement"]
check(sizes["facet_distance"] > 0 and sizes["surface_edge_length"] > 0,
      "the automatic sizes the mesher used are recorded: %r" % sizes)
rounds = doc["refinement"]["extra_rounds"]
check(("extra refinement round" in summary) == (rounds > 0),
      "summary says refinement rounds when they ran (%d): %r" % (rounds, summary))
shutil.rmtree(os.path.dirname(out), ignore_errors=True)
print("test_quality_record: OK")
