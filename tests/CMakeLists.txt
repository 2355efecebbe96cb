# One folder of tests per module; each registers its tests with stwp_add_test().
foreach(dir core sim global frontend backend local waypoints experiments install ros)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
# Every benchmark binary (-DSTWP_BUILD_BENCHMARKS=ON) runs one quick benchmark of its own and
# writes its JSON (tests/bench_smoke.cmake).
foreach(pair "sim;BM_SimulatorControlStep/obstacles:0/occlusion:0" "global;BM_Landmarks/office" "frontend;BM_GraphBuild/5/"
             "backend;^Horizon/.*/0$" "local;BM_OrcaPlannerAct/5")
  list(GET pair 0 module)
  list(GET pair 1 filter)
  if(TARGET stwp-bench-${module})
    add_test(NAME bench_${module}_smoke
             COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:stwp-bench-${module}> -DFILTER=${filter}
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bench_${module}_smoke.json
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.cmake)
  endif()
endforeach()
stwp_label_tests()
