# stwp-run gives exactly the main experiment's episode (cmake -P): a tiny stwp-experiment sweep
# of two cells, then stwp-run on cell 1, episode 2, both from the run's manifest (--from) and
# from the same flags (--obstacles/--speed with the sweep's lists); its metrics.json must be the
# episodes.jsonl line of that episode, byte for byte. The same for a suite scene of stwp-scenes
# (--suite --label). -DEXPERIMENT=<stwp-experiment> -DRUN=<stwp-run> -DSCENES=<stwp-scenes>
# -DOUT=<dir>.
file(REMOVE_RECURSE ${OUT})

# The episodes.jsonl line of (cell, episode, generator name) in run directory `dir`.
function(record_line dir cell episode generator result)
  file(STRINGS ${dir}/episodes.jsonl lines)
  foreach(line IN LISTS lines)
    string(JSON c GET "${line}" cell)
    string(JSON e GET "${line}" episode)
    string(JSON g GET "${line}" generator)
    if(c EQUAL cell AND e EQUAL episode AND g STREQUAL generator)
      set(${result} "${line}" PARENT_SCOPE)
      return()
    endif()
  endforeach()
  message(FATAL_ERROR "no record of cell ${cell} episode ${episode} ${generator} in ${dir}")
endfunction()

function(run_checked)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${ARGN}\nfailed (${rc}):\n${out}\n${err}")
  endif()
endfunction()

function(expect_same metrics_file expected what)
  file(STRINGS ${metrics_file} got)
  if(NOT got STREQUAL expected)
    message(FATAL_ERROR "${what}: stwp-run's metrics differ from the experiment's record\n"
                        "stwp-run:   ${got}\nexperiment: ${expected}")
  endif()
endfunction()

# Generated office crowds: cells office_n2_v0.3 (0) and office_n2_v0.5 (1), 3 episodes each.
set(sweep --obstacles 2 --speeds 0.3,0.5 --episodes 3 --generators goal-only,sh-wp
          --local straight --time-limit 15 --seed 4 --traces 0)
run_checked(${EXPERIMENT} ${sweep} --out ${OUT}/exp)
record_line(${OUT}/exp 1 2 SH-WP expected)
string(JSON label GET "${expected}" label)
if(NOT label STREQUAL "office_n2_v0.5")
  message(FATAL_ERROR "cell 1 is ${label}")
endif()
run_checked(${RUN} --from ${OUT}/exp --cell 1 --episode 2 --generator sh-wp --out ${OUT}/from)
expect_same(${OUT}/from/metrics.json "${expected}" "--from --cell 1 --episode 2")
run_checked(${RUN} --from ${OUT}/exp --label office_n2_v0.5 --episode 2 --generator sh-wp
            --out ${OUT}/label)
expect_same(${OUT}/label/metrics.json "${expected}" "--from --label office_n2_v0.5")
run_checked(${RUN} --obstacles 2 --speed 0.5 --sweep-obstacles 2 --sweep-speeds 0.3,0.5
            --episode 2 --generator sh-wp --local straight --time-limit 15 --seed 4
            --out ${OUT}/flags)
expect_same(${OUT}/flags/metrics.json "${expected}" "--obstacles 2 --speed 0.5 (sweep 0.3,0.5)")
# Another episode differs (the comparison can fail).
record_line(${OUT}/exp 1 1 SH-WP other)
if(other STREQUAL expected)
  message(FATAL_ERROR "episodes 1 and 2 of cell 1 have the same record")
endif()
# Without the sweep's speed list the cell is cell 0 of a one-cell sweep: another crowd.
run_checked(${RUN} --obstacles 2 --speed 0.5 --episode 2 --generator sh-wp --local straight
            --time-limit 15 --seed 4 --out ${OUT}/alone)
file(STRINGS ${OUT}/alone/metrics.json alone)
if(alone STREQUAL expected)
  message(FATAL_ERROR "cell 0 of a one-cell sweep gave cell 1's record")
endif()

# A suite of stwp-scenes: cell = scene, with per-episode phase jitter.
run_checked(${SCENES} --out ${OUT}/suite --count 2 --seed 3 --kinds office)
set(suite_sweep --suite ${OUT}/suite --episodes 2 --generators sh-wp --local straight
                --time-limit 15 --traces 0)
run_checked(${EXPERIMENT} ${suite_sweep} --out ${OUT}/suite_exp)
record_line(${OUT}/suite_exp 1 1 SH-WP suite_expected)
string(JSON scene GET "${suite_expected}" label)
run_checked(${RUN} --suite ${OUT}/suite --label ${scene} --episode 1 --generator sh-wp
            --local straight --time-limit 15 --out ${OUT}/suite_run)
expect_same(${OUT}/suite_run/metrics.json "${suite_expected}" "--suite --label ${scene}")
message(STATUS "stwp-run = stwp-experiment on office cell 1 episode 2 and scene ${scene} episode 1")
