# The sanitized test run's reports folder (cmake -DREPORTS=folder -DMODE=clear|check -P ...).
# The Python and MPI tests run the plugin in ParaView processes, some of them started by the
# test itself (the tissuemesh command, a second pvpython) with their output captured by the
# test, so a finding there could go unseen; AddressSanitizer and UndefinedBehaviorSanitizer write
# every report into this folder instead (log_path). "clear" empties it before the tests, "check"
# runs after them and fails, printing each report, if any process wrote one.
if (MODE STREQUAL "clear")
  file(REMOVE_RECURSE "${REPORTS}")
  file(MAKE_DIRECTORY "${REPORTS}")
elseif (MODE STREQUAL "check")
  file(GLOB reports "${REPORTS}/*")
  if (reports)
    list(LENGTH reports count)
    foreach (report IN LISTS reports)
      file(READ "${report}" text)
      message("==== ${report}\n${text}")
    endforeach ()
    message(FATAL_ERROR "${count} sanitizer report(s) in ${REPORTS}")
  endif ()
  message("no sanitizer reports in ${REPORTS}")
else ()
  message(FATAL_ERROR "MODE must be clear or check, not '${MODE}'")
endif ()
