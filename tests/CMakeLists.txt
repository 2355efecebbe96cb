# One folder of tests per module; each registers its tests with stwp_add_test().
foreach(dir core global frontend backend local experiments install ros)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
