# Every module's sources; new files are picked up at the next configure.
file(GLOB_RECURSE STAIRCASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(staircase ${STAIRCASE_SOURCES})
add_library(staircase::staircase ALIAS staircase)
target_include_directories(staircase PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(staircase PUBLIC cxx_std_20)
target_link_libraries(staircase
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX fmt::fmt nlohmann_json::nlohmann_json PkgConfig::TOMLPLUSPLUS
  PUBLIC staircase_suitesparse
  PRIVATE staircase_options PkgConfig::CLP)
# The SEM's triangular solves reproduce klu_solve to the bit: no fused multiply-adds there, whatever
# the target (STAIRCASE_NATIVE).
set_source_files_properties(sem/sparse_rhs_solve.cpp sem/supernodal_triangle.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
