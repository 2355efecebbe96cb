# Every *_test.cpp here is one ctest test named sim_<file>, linked against stwp::sim.
file(GLOB STWP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${STWP_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  stwp_add_test(sim_${stem} ${src} stwp::sim)
endforeach()
stwp_label_tests()
