# Runs a libFuzzer harness for a bounded number of inputs: cmake -DFUZZER=... -DSEEDS=<seed
# folder> -DWORK=<scratch folder> -DRUNS=n -DSECONDS=s -P RunFuzzer.cmake
# New inputs go to a fresh scratch corpus, never into the committed seeds.
set(corpus "${WORK}/corpus")
set(artifacts "${WORK}/artifacts/")
file(REMOVE_RECURSE "${corpus}")
file(MAKE_DIRECTORY "${corpus}" "${artifacts}")
execute_process(
  COMMAND "${FUZZER}" -runs=${RUNS} -max_total_time=${SECONDS} -malloc_limit_mb=512
    -max_len=8192 -print_final_stats=1 -artifact_prefix=${artifacts} "${corpus}" "${SEEDS}"
  RESULT_VARIABLE result)
if (NOT result EQUAL 0)
  message(FATAL_ERROR "the fuzz harness failed (exit ${result}); the failing input is in ${artifacts}")
endif ()
message(STATUS "fuzzing passed")
