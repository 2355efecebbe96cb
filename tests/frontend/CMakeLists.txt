# Every *_test.cpp here is one ctest test named frontend_<file>, linked against stwp::frontend.
file(GLOB STWP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${STWP_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  stwp_add_test(frontend_${stem} ${src} stwp::frontend)
endforeach()
stwp_label_tests()
