"""What the pvpython tests share: loading the plugin from the build tree, finding data, skipping.

Tests are plain scripts run by CTest with pvpython; a failed check raises, a missing data file
exits with code 77, which CTest reports as skipped.
"""
import os
import sys

SKIP = 77


def load_plugin(ns):
    """Loads the TissueMesh plugin (TISSUEMESH_PLUGIN, set by CTest) into the namespace ns."""
    from paraview.simple import LoadPlugin
    path = os.environ.get("TISSUEMESH_PLUGIN")
    if not path or not os.path.exists(path):
        raise RuntimeError("TISSUEMESH_PLUGIN does not name the built plugin: %r" % path)
    LoadPlugin(path, remote=False, ns=ns)


def shared_data(name):
    """Path of a real meristem file in ../shared/data; skips the test when it is absent."""
    folder = os.environ.get("TISSUEMESH_SHARED_DATA") or os.path.join(
        os.environ.get("TISSUEMESH_SOURCE_DIR", "."), "..", "shared", "data")
    path = os.path.join(folder, name)
    if not os.path.exists(path):
        print("SKIPPED: shared data file %s is absent (folder %s)" % (name, folder))
        sys.exit(SKIP)
    return path


def sample_data(name):
    """Path of a file in the project's Data/ folder (always present in a checkout)."""
    folder = os.environ.get("TISSUEMESH_SAMPLE_DATA") or os.path.join(
        os.environ.get("TISSUEMESH_SOURCE_DIR", "."), "Data")
    path = os.path.join(folder, name)
    if not os.path.exists(path):
        raise RuntimeError("sample data file %s is missing from %s" % (name, folder))
    return path


def check(condition, message):
    """Raises with a message when condition is false (assert is stripped under -O)."""
    if not condition:
        raise AssertionError(message)
