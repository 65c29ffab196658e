"""The command's output folder (tissuemesh.output_folder): what --force may replace.

- a new folder appears only at commit, with the user's usual permissions and a manifest;
- an earlier run's folder is replaced whole (files it no longer writes go too);
- a folder holding the input, a user's file, a foreign sub-folder or an invalid manifest is
  refused, the foreign entries are named, and nothing in it changes;
- an empty existing folder (for example the current folder) is filled;
- staging folders of dead runs are removed, unless they hold something a run did not write.
"""
import json
import os
import shutil
import sys
import tempfile

import tmtest
from tissuemesh.output_folder import (MANIFEST, OutputFolder, OutputFolderError,
                                      remove_stale_staging)


def write_run(path, names, overwrite=False, inputs=()):
    folder = OutputFolder(path, overwrite=overwrite, inputs=inputs)
    for name in names:
        with open(folder.file(name), "w") as f:
            f.write(name)
    folder.commit()
    return folder


def snapshot(path):
    state = {}
    for root, dirs, files in os.walk(path):
        for name in dirs + files:
            full = os.path.join(root, name)
            state[os.path.relpath(full, path)] = (open(full).read() if os.path.isfile(full)
                                                  else None)
    return state


def refused(path, expected, inputs=()):
    before = snapshot(path)
    try:
        OutputFolder(path, overwrite=True, inputs=inputs)
    except OutputFolderError as error:
        tmtest.check(expected in str(error), "message %r lacks %r" % (str(error), expected))
        tmtest.check(snapshot(path) == before, "a refused folder was changed: %s" % path)
        tmtest.check(not [e for e in os.listdir(os.path.dirname(path)) if ".partial-" in e],
                     "a refused run left a staging folder")
        return str(error)
    raise AssertionError("the folder %s was accepted for --force" % path)


def main():
    work = tempfile.mkdtemp(prefix="tissuemesh-folder-test-")
    try:
        out = os.path.join(work, "out")
        folder = OutputFolder(out)
        with open(folder.file("mesh.vtp"), "w") as f:
            f.write("x")
        tmtest.check(not os.path.exists(out), "the output folder appeared before commit")
        folder.commit()
        mode = os.stat(out).st_mode & 0o777
        mask = os.umask(0)
        os.umask(mask)
        tmtest.check(mode == 0o777 & ~mask, "folder mode %o, expected %o" % (mode, 0o777 & ~mask))
        manifest = json.load(open(os.path.join(out, MANIFEST)))
        tmtest.check(manifest["files"] == ["mesh.vtp"], "manifest: %r" % manifest)

        try:
            OutputFolder(out)
            raise AssertionError("an existing folder was accepted without --force")
        except OutputFolderError as error:
            tmtest.check("exists already" in str(error), str(error))

        # --force replaces an earlier run's folder whole: its files that this run does not
        # write go too.
        write_run(out, ["mesh.vtp", "old.csv"], overwrite=True)
        write_run(out, ["mesh.vtp", "quality.json"], overwrite=True)
        tmtest.check(sorted(os.listdir(out)) == sorted([MANIFEST, "mesh.vtp", "quality.json"]),
                     "after --force: %r" % os.listdir(out))

        # A user's file in it: refused, named, nothing touched.
        open(os.path.join(out, "notes.txt"), "w").write("mine")
        message = refused(out, "notes.txt")
        tmtest.check("1 file(s)" in message, message)
        os.remove(os.path.join(out, "notes.txt"))
        os.mkdir(os.path.join(out, "figures"))
        refused(out, "figures")
        os.rmdir(os.path.join(out, "figures"))

        # The input inside the output folder: refused even when the manifest names it.
        image = os.path.join(out, "mesh.vtp")
        refused(out, "holds the input", inputs=[image])

        # A folder of the user's, with no manifest (for example the current folder).
        data = os.path.join(work, "exp")
        os.mkdir(data)
        for name in ("segmentation.inr.gz", "readme.md", "a", "b", "c", "d"):
            open(os.path.join(data, name), "w").write(name)
        message = refused(data, "6 file(s)")
        tmtest.check("and 1 more" in message, "long lists are shortened: " + message)
        refused(data, "holds the input", inputs=[os.path.join(data, "segmentation.inr.gz")])
        # A manifest that is not ours does not make anything replaceable.
        with open(os.path.join(data, MANIFEST), "w") as f:
            json.dump({"files": ["readme.md"]}, f)
        refused(data, "readme.md")

        # An empty existing folder is simply filled.
        empty = os.path.join(work, "empty")
        os.mkdir(empty)
        write_run(empty, ["mesh.vtp"], overwrite=True)
        tmtest.check(sorted(os.listdir(empty)) == sorted([MANIFEST, "mesh.vtp"]),
                     "empty folder: %r" % os.listdir(empty))

        # A discarded run leaves nothing, and nothing of an existing folder changes.
        before = snapshot(out)
        folder = OutputFolder(out, overwrite=True)
        open(folder.file("mesh.vtp"), "w").write("new")
        folder.discard()
        tmtest.check(snapshot(out) == before, "discard changed the existing folder")
        tmtest.check(not [e for e in os.listdir(work) if ".partial-" in e],
                     "discard left a staging folder")

        # Staging folders of dead runs: removed when they hold only their run's files.
        dead = 2 ** 22 + 12345  # above the default pid_max: no such process
        stale = os.path.join(work, ".out.partial-%d-abcd" % dead)
        os.mkdir(stale)
        open(os.path.join(stale, "mesh.vtp"), "w").write("half")
        with open(os.path.join(stale, ".tissuemesh-staging"), "w") as f:
            json.dump({"pid": dead, "files": ["mesh.vtp"]}, f)
        kept = os.path.join(work, ".out.partial-%d-efgh" % dead)
        shutil.copytree(stale, kept)
        open(os.path.join(kept, "user.txt"), "w").write("not a run's")
        alive = os.path.join(work, ".out.partial-%d-ijkl" % os.getppid())
        shutil.copytree(stale, alive)
        tmtest.check(remove_stale_staging(work, "out") == 1, "stale staging not removed")
        tmtest.check(not os.path.exists(stale) and os.path.exists(kept) and
                     os.path.exists(alive), "wrong staging folders removed")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("passed")


if __name__ == "__main__":
    sys.exit(main())
