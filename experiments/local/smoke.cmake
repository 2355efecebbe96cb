# Smoke test of stwp-train-cadrl and stwp-eval-local (cmake -P): a tiny training run (a few
# demonstration and RL episodes) writes the weights, the configuration with its result, the
# learning curve (CSV and SVG); stwp-eval-local evaluates those weights and ORCA on a few
# circle-crossing episodes and writes their summaries. -DTRAIN=<stwp-train-cadrl>
# -DEVAL=<stwp-eval-local> -DOUT=<dir>.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
file(WRITE ${OUT}/tiny.json
  "{\"il_epochs\": 2, \"batches_per_episode\": 2, \"validation_every\": 0,\n"
  " \"epsilon_decay_episodes\": 4}\n")
execute_process(COMMAND ${TRAIN} --config ${OUT}/tiny.json --seed 3 --episodes-il 8 --episodes-rl 4
                        --out ${OUT}/tiny.bin
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "stwp-train-cadrl failed (${rc}):\n${out}\n${err}")
endif()
foreach(f tiny.bin tiny.bin.config.json tiny.bin.curve.csv tiny.bin.curve.svg)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "stwp-train-cadrl did not write ${f}:\n${out}")
  endif()
endforeach()
file(SIZE ${OUT}/tiny.bin weight_bytes)
if(weight_bytes LESS 1000)
  message(FATAL_ERROR "tiny.bin has ${weight_bytes} bytes")
endif()
file(READ ${OUT}/tiny.bin.config.json config)
string(JSON il GET "${config}" episodes_il)
string(JSON status GET "${config}" result status)
string(JSON rl_run GET "${config}" result rl_episodes_run)
if(NOT il EQUAL 8 OR NOT rl_run EQUAL 4)
  message(FATAL_ERROR "config.json: episodes_il ${il}, rl_episodes_run ${rl_run} (status ${status})")
endif()
file(STRINGS ${OUT}/tiny.bin.curve.csv curve)
list(LENGTH curve curve_lines)
list(GET curve 0 curve_header)
if(curve_lines LESS 2 OR NOT curve_header MATCHES "phase")
  message(FATAL_ERROR "curve.csv: ${curve_lines} lines, header ${curve_header}")
endif()
file(READ ${OUT}/tiny.bin.curve.svg svg LIMIT 300)
if(NOT svg MATCHES "<svg")
  message(FATAL_ERROR "curve.svg is no SVG")
endif()

foreach(local cadrl orca)
  execute_process(COMMAND ${EVAL} --local ${local} --weights ${OUT}/tiny.bin --episodes 3 --seed 2
                          --agents 3 --time-limit 15 --per-episode --out ${OUT}/eval_${local}.json
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "stwp-eval-local --local ${local} failed (${rc}):\n${out}\n${err}")
  endif()
  file(READ ${OUT}/eval_${local}.json summary)
  string(JSON outcomes LENGTH "${summary}" outcomes)
  string(JSON success GET "${summary}" success_rate)
  string(JSON collision GET "${summary}" collision_rate)
  string(JSON timeout GET "${summary}" timeout_rate)
  if(NOT outcomes EQUAL 3)
    message(FATAL_ERROR "eval_${local}.json: ${outcomes} outcomes for 3 episodes")
  endif()
  foreach(rate ${success} ${collision} ${timeout})
    if(rate LESS 0 OR rate GREATER 1)
      message(FATAL_ERROR "eval_${local}.json: rate ${rate} outside [0, 1]")
    endif()
  endforeach()
endforeach()
message(STATUS "stwp-train-cadrl / stwp-eval-local smoke: ${weight_bytes} bytes of weights, "
               "training status ${status}")
