# Every *_test.cpp here is one ctest test named waypoints_<file>, linked against
# stwp::waypoints (and stwp::sim, whose office map some of them plan on).
file(GLOB STWP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${STWP_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  stwp_add_test(waypoints_${stem} ${src} stwp::waypoints stwp::sim)
endforeach()
stwp_label_tests()
