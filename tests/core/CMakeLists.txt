# Every *_test.cpp here is one ctest test named core_<file>, linked against stwp::core
# (and stwp::sim: some take its built-in office map as input).
file(GLOB STWP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${STWP_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  stwp_add_test(core_${stem} ${src} stwp::core stwp::sim)
endforeach()
stwp_label_tests()
