# Proves the installed package works: install into a temporary prefix, then configure, build
# and run a tiny consumer project that does find_package(stwp) and links stwp::stwp.
# Not registered in sanitizer or fuzz builds (the installed static libraries carry ASan
# and coverage symbols).
if(NOT STWP_SANITIZE AND NOT STWP_BUILD_FUZZERS)
  add_test(NAME install_consumer
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.sh ${CMAKE_BINARY_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer-work)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
endif()
stwp_label_tests()
