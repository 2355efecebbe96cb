# Every *_test.cpp here is one ctest test named backend_<file>, linked against stwp::backend.
file(GLOB STWP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${STWP_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  stwp_add_test(backend_${stem} ${src} stwp::backend)
endforeach()
stwp_label_tests()
