"""The command's output folder: filled under a temporary name, put in place when complete, and
replaced by `--force` only where every file in it was written by an earlier run.

A run writes its files into a hidden staging folder beside the requested one
(`.NAME.partial-PID-XXXX`), so that an interrupted run never leaves a folder that looks finished.
When the run is complete, the staging folder becomes the output folder, or, when an earlier
run's output folder is being replaced, the earlier run's files are removed one by one and the new
ones moved in. Each output folder holds a manifest (`MANIFEST`) naming the files the run wrote;
that manifest is the only proof of ownership `--force` accepts. A folder that holds the input,
or anything not named in its manifest, is refused and the foreign entries are named. Nothing is
ever removed by a recursive delete of a folder the command did not create.

Staging folders of runs that died (a crash, a kill) are removed by the next run into the same
parent folder, when their process is gone and they hold only the files a run writes.
"""
import json
import os
import re
import tempfile

MANIFEST = ".tissuemesh-manifest.json"
_STAGING_MARK = ".tissuemesh-staging"
_MAX_NAMED = 5


class OutputFolderError(OSError):
    """The output folder cannot be used; the message says why and what to do."""


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _inside(path, folder):
    path, folder = os.path.realpath(path), os.path.realpath(folder)
    return path == folder or path.startswith(folder.rstrip(os.sep) + os.sep)


def _manifest_files(folder):
    """The entries the manifest of `folder` names, or None when it has no valid manifest."""
    try:
        with open(os.path.join(folder, MANIFEST)) as f:
            doc = json.load(f)
    except (OSError, ValueError):
        return None
    files = doc.get("files") if isinstance(doc, dict) else None
    if doc.get("written_by") != "tissuemesh" or not isinstance(files, list):
        return None
    return {name for name in files if isinstance(name, str) and os.sep not in name and
            name not in ("", ".", "..")}


def foreign_entries(folder):
    """The entries of `folder` that no run of the command wrote (sorted). A listed entry that is
    a folder must itself be an output folder with nothing foreign inside."""
    entries = sorted(os.listdir(folder))
    owned = _manifest_files(folder)
    if owned is None:
        return [e for e in entries if e != MANIFEST] or ([MANIFEST] if MANIFEST in entries
                                                          else [])
    foreign = []
    for entry in entries:
        path = os.path.join(folder, entry)
        if entry == MANIFEST:
            continue
        if entry not in owned or os.path.islink(path):
            foreign.append(entry)
        elif os.path.isdir(path):
            foreign.extend(os.path.join(entry, inner) for inner in foreign_entries(path))
        elif not os.path.isfile(path):
            foreign.append(entry)
    return foreign


def _remove_owned(folder):
    """Removes what the manifest of `folder` names (verified foreign-free), then the manifest."""
    for entry in sorted(_manifest_files(folder) or ()):
        path = os.path.join(folder, entry)
        if os.path.isdir(path) and not os.path.islink(path):
            _remove_owned(path)
            os.rmdir(path)
        elif os.path.isfile(path):
            os.remove(path)
    if os.path.exists(os.path.join(folder, MANIFEST)):
        os.remove(os.path.join(folder, MANIFEST))


def _describe(names):
    shown = ", ".join(names[:_MAX_NAMED])
    more = len(names) - _MAX_NAMED
    return shown + (" and %d more" % more if more > 0 else "")


def _pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_staging(parent, name):
    """Removes the staging folders `.NAME.partial-*` in `parent` whose run has died, when they
    hold nothing but that run's own files; returns how many it removed."""
    removed = 0
    pattern = re.compile(r"^\.%s\.partial-(\d+)-" % re.escape(name))
    try:
        candidates = os.listdir(parent)
    except OSError:
        return 0
    for entry in candidates:
        match = pattern.match(entry)
        path = os.path.join(parent, entry)
        if not match or os.path.islink(path) or not os.path.isdir(path):
            continue
        if int(match.group(1)) != os.getpid() and _pid_alive(int(match.group(1))):
            continue
        try:
            with open(os.path.join(path, _STAGING_MARK)) as f:
                written = set(json.load(f).get("files", []))
        except (OSError, ValueError, AttributeError):
            continue  # not a staging folder of ours
        inner = set(os.listdir(path)) - {_STAGING_MARK}
        if not inner <= written or any(not os.path.isfile(os.path.join(path, e)) or
                                       os.path.islink(os.path.join(path, e)) for e in inner):
            continue
        for e in inner:
            os.remove(os.path.join(path, e))
        os.remove(os.path.join(path, _STAGING_MARK))
        os.rmdir(path)
        removed += 1
    return removed


class OutputFolder:
    """A folder filled under a temporary name and put into place by commit().

    `inputs` are the paths the run reads: an output folder that holds one of them is refused
    even with `overwrite`.
    """

    def __init__(self, path, overwrite=False, inputs=()):
        self.path = os.path.abspath(path)
        self.name = os.path.basename(self.path.rstrip(os.sep)) or self.path
        parent = os.path.dirname(self.path)
        if not os.path.isdir(parent):
            raise OutputFolderError("the parent folder %s does not exist" % parent)
        for source in inputs:
            if _inside(source, self.path):
                raise OutputFolderError("the output folder %s holds the input %s: choose "
                                        "another output folder" % (self.path, source))
        if os.path.lexists(self.path):
            if not os.path.isdir(self.path) or os.path.islink(self.path):
                raise OutputFolderError("%s exists and is not a folder" % self.path)
            if not overwrite:
                raise OutputFolderError("output folder %s exists already (use --force to "
                                        "replace the output of an earlier run)" % self.path)
            self._check_replaceable()
        self.overwrite = overwrite
        remove_stale_staging(parent, self.name)
        self.staging = tempfile.mkdtemp(
            prefix=".%s.partial-%d-" % (self.name, os.getpid()), dir=parent)
        self.written = []
        self._mark()

    def _check_replaceable(self):
        foreign = foreign_entries(self.path)
        if foreign:
            raise OutputFolderError(
                "--force replaces only the output of an earlier tissuemesh run, and %s holds "
                "%d file(s) that tissuemesh did not write: %s; move them away or choose another "
                "output folder" % (self.path, len(foreign), _describe(foreign)))

    def _mark(self):
        with open(os.path.join(self.staging, _STAGING_MARK), "w") as f:
            json.dump({"pid": os.getpid(), "files": self.written}, f)

    def file(self, name):
        """The staging path of output `name`, recorded as written by this run."""
        if name not in self.written:
            self.written.append(name)
            self._mark()
        return os.path.join(self.staging, name)

    def commit(self):
        """Puts the finished files in place: a new folder, or the earlier run's replaced."""
        names = [n for n in self.written if os.path.lexists(os.path.join(self.staging, n))]
        with open(os.path.join(self.staging, MANIFEST), "w") as f:
            json.dump({"written_by": "tissuemesh", "files": names}, f, indent=1)
        os.remove(os.path.join(self.staging, _STAGING_MARK))
        os.chmod(self.staging, 0o777 & ~_umask())
        if not os.path.lexists(self.path):
            try:
                os.rename(self.staging, self.path)  # fails if a non-empty folder appeared
                return
            except OSError:
                if not os.path.isdir(self.path):
                    raise
        if not self.overwrite:
            raise OutputFolderError("output folder %s appeared during the run; nothing was "
                                    "written into it" % self.path)
        self._check_replaceable()
        _remove_owned(self.path)
        for name in names + [MANIFEST]:
            os.replace(os.path.join(self.staging, name), os.path.join(self.path, name))
        os.rmdir(self.staging)

    def discard(self):
        """Removes the staging folder and the files this run wrote into it."""
        if not os.path.isdir(self.staging):
            return
        for name in self.written + [MANIFEST, _STAGING_MARK]:
            path = os.path.join(self.staging, name)
            if os.path.isfile(path) and not os.path.islink(path):
                os.remove(path)
        try:
            os.rmdir(self.staging)
        except OSError:
            pass  # something else was put there: leave it
