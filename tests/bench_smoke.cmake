# Smoke test of a Google Benchmark binary (cmake -P): one benchmark (FILTER) for a moment,
# written as JSON that has one entry of that name with a positive time. -DBENCH=<binary>
# -DFILTER=<regex> -DOUT=<file.json>.
file(REMOVE ${OUT})
execute_process(COMMAND ${BENCH} --benchmark_filter=${FILTER} --benchmark_min_time=0.01
                        --benchmark_repetitions=1 --benchmark_out=${OUT} --benchmark_out_format=json
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT})
  message(FATAL_ERROR "${BENCH} --benchmark_filter=${FILTER} failed (${rc}):\n${out}\n${err}")
endif()
file(READ ${OUT} json)
string(JSON n LENGTH "${json}" benchmarks)
if(n LESS 1)
  message(FATAL_ERROR "${OUT}: no benchmark matched ${FILTER}")
endif()
string(JSON name GET "${json}" benchmarks 0 name)
string(JSON time GET "${json}" benchmarks 0 real_time)
string(JSON iterations GET "${json}" benchmarks 0 iterations)
if(NOT name MATCHES "${FILTER}" OR NOT time GREATER 0 OR NOT iterations GREATER 0)
  message(FATAL_ERROR "${OUT}: ${name}, real_time ${time}, iterations ${iterations}")
endif()
message(STATUS "${name}: ${time} per iteration, ${iterations} iterations")
