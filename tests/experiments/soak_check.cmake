# Runs stwp-soak (cmake -P, with -DSOAK=<binary> -DEPISODES=<n> -DOUT=<json> [-DJOBS=<n>]
# [-DEXTRA="--faults"]) and checks its report: every episode has an outcome, no exception
# escaped, no planner error, and the exit status is 0.
if(NOT DEFINED JOBS)
  set(JOBS 2)
endif()
separate_arguments(extra UNIX_COMMAND "${EXTRA}")
execute_process(COMMAND ${SOAK} --episodes ${EPISODES} --jobs ${JOBS} --rss-every 10 --quiet
                        --out ${OUT} ${extra}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}")
if(NOT EXISTS ${OUT})
  message(FATAL_ERROR "stwp-soak wrote no report (exit ${rc}):\n${err}")
endif()
file(READ ${OUT} json)
string(JSON episodes GET "${json}" episodes)
string(JSON with_outcome GET "${json}" with_outcome)
string(JSON exceptions GET "${json}" exceptions)
string(JSON planner_errors GET "${json}" planner_errors)
string(JSON peak GET "${json}" peak_rss_kb)
message("episodes ${episodes}, with an outcome ${with_outcome}, exceptions ${exceptions}, "
        "planner errors ${planner_errors}, peak RSS ${peak} KiB")
if(NOT episodes EQUAL EPISODES OR NOT with_outcome EQUAL EPISODES)
  message(FATAL_ERROR "expected ${EPISODES} episodes, all with an outcome")
endif()
if(NOT exceptions EQUAL 0 OR NOT planner_errors EQUAL 0)
  message(FATAL_ERROR "exceptions or planner errors in the soak (see the episodes above)")
endif()
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "stwp-soak exited with ${rc}:\n${err}")
endif()
