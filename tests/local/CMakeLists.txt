# Every *_test.cpp here is one ctest test named local_<file>, linked against stwp::local.
file(GLOB STWP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${STWP_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  stwp_add_test(local_${stem} ${src} stwp::local)
endforeach()
stwp_label_tests()
