# stwp::bspline_ceres — the Ceres side of the shared B-spline optimisation layer
# (stwp/core/bspline_terms.hpp): header-only, core + Ceres. stwp::global and stwp::backend
# link it; core itself does not link Ceres.
add_library(stwp_bspline_ceres INTERFACE)
add_library(stwp::bspline_ceres ALIAS stwp_bspline_ceres)
set_target_properties(stwp_bspline_ceres PROPERTIES EXPORT_NAME bspline_ceres)
target_include_directories(stwp_bspline_ceres INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(stwp_bspline_ceres INTERFACE stwp::core Ceres::ceres)
install(TARGETS stwp_bspline_ceres EXPORT stwpTargets)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
