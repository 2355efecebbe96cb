# Smoke test of stwp-plan (cmake -P): the .scen queries of a small room map are all solved
# with a clear robot disc; a single query on the 0.2 m painting writes a picture; a missing
# map file is a clear error naming it (exit status 2: bad input).
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${PLAN} --map ${DATA}/rooms.map --scen ${DATA}/rooms.map.scen
                        --json ${OUT}/scen.json --csv ${OUT}/scen.csv
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "stwp-plan --scen failed (${rc}):\n${out}\n${err}")
endif()
file(READ ${OUT}/scen.json json)
string(JSON queries GET "${json}" queries)
string(JSON solved GET "${json}" solved)
string(JSON clear GET "${json}" disc_clear)
if(NOT queries EQUAL 8 OR NOT solved EQUAL 8 OR NOT clear EQUAL 8)
  message(FATAL_ERROR "expected 8 queries, all solved and clear; got ${queries} / ${solved} / ${clear}\n${out}")
endif()
foreach(i RANGE 7)
  string(JSON ratio GET "${json}" results ${i} ratio)
  if(ratio GREATER 1.3 OR ratio LESS 0.8)
    message(FATAL_ERROR "query ${i}: length / optimum = ${ratio}\n${out}")
  endif()
endforeach()

execute_process(COMMAND ${PLAN} --map ${DATA}/rooms.map --paint 5 --start 2.5,2.5
                        --goal 27.5,12.5 --svg ${OUT}/single.svg
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/single.svg)
  message(FATAL_ERROR "stwp-plan single query failed (${rc}):\n${out}\n${err}")
endif()

execute_process(COMMAND ${PLAN} --map ${DATA}/missing.map --start 1,1 --goal 2,2
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "missing.map")
  message(FATAL_ERROR "a missing map should fail with its name (${rc}):\n${err}")
endif()
