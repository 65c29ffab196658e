"""The same input and parameters give the same mesh, bit for bit, by default: 5 runs of the
`tissuemesh` command with 1 and with 2 threads write identical mesh.vtp files, on the bundled
sample and on the real crop and meristem (when ../shared/data has them).
"""
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile

import tmtest

COMMAND = os.path.join(os.environ["TISSUEMESH_BINARY_DIR"], "bin", "tissuemesh")
# Runs per image and thread count; the sanitized test configuration sets 1 (one run takes
# several times longer there, and the 1- and 2-thread meshes must still be equal).
RUNS = int(os.environ.get("TISSUEMESH_DETERMINISM_RUNS", "5"))


def mesh_digest(image, out, threads):
    proc = subprocess.run([COMMAND, image, "-o", out, "--threads", str(threads)],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=900)
    tmtest.check(proc.returncode == 0, "tissuemesh failed on %s: %s" % (image, proc.stderr))
    with open(os.path.join(out, "mesh.vtp"), "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()
    shutil.rmtree(out)
    return digest


def main():
    work = tempfile.mkdtemp(prefix="tissuemesh-determinism-")
    images = [tmtest.sample_data("synthetic-meristem.inr.gz")]
    folder = os.environ.get("TISSUEMESH_SHARED_DATA", "")
    for name in ("sam-crop-114cells.inr.gz", "sam-977cells.inr.gz"):
        path = os.path.join(folder, name)
        if os.path.exists(path):
            images.append(path)
        else:
            print("%s absent from TISSUEMESH_SHARED_DATA: not run" % name)
    try:
        for image in images:
            digests = set()
            for threads in (1, 2):
                for run in range(RUNS):
                    digests.add(mesh_digest(image, os.path.join(work, "out"), threads))
            tmtest.check(len(digests) == 1, "%s: %d different meshes in %d runs" %
                         (os.path.basename(image), len(digests), 2 * RUNS))
            print("%s: %d runs on 1 and 2 threads, one mesh %s" %
                  (os.path.basename(image), 2 * RUNS, digests.pop()[:16]))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("passed")


if __name__ == "__main__":
    sys.exit(main())
