"""Imported at start-up by every Python process of the sanitized tests (pvpython, pvbatch and
the ones a test starts, such as the tissuemesh command): Testing/CMakeLists.txt puts this
folder first on their PYTHONPATH, and only in the TISSUEMESH_SANITIZE configuration.

GCC's UndefinedBehaviorSanitizer runtime (libubsan) ignores the log_path of UBSAN_OPTIONS when
the AddressSanitizer runtime is in the process too: its own call to __sanitizer_set_report_path
binds to libasan's. Its reports would then go to stderr, which a test that captures the output
of a program it starts may never show. This sets libubsan's report path itself, so that every
report lands in the folder Sanitizers.reports checks. (It shadows Debian's sitecustomize, which
only installs apport's hook when apport is present.)
"""
import ctypes
import os

for _option in os.environ.get("UBSAN_OPTIONS", "").split(":"):
    if _option.startswith("log_path="):
        ctypes.CDLL("libubsan.so.1").__sanitizer_set_report_path(
            _option[len("log_path="):].encode())
