# Every module's sources; new files are picked up at the next configure.
file(GLOB_RECURSE STAIRCASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(staircase ${STAIRCASE_SOURCES})
add_library(staircase::staircase ALIAS staircase)
target_include_directories(staircase PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/scenarios>)
target_link_libraries(staircase
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX fmt::fmt nlohmann_json::nlohmann_json PkgConfig::TOMLPLUSPLUS
  PRIVATE staircase_options)

# SuiteSparseQR (Debian libsuitesparse-dev, no CMake config in 5.12): the rank of the equilibrium
# matrix for the force indeterminacy (sem/indeterminacy.cpp).
find_path(SPQR_INCLUDE_DIR SuiteSparseQR.hpp PATH_SUFFIXES suitesparse REQUIRED)
find_library(SPQR_LIBRARY spqr REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
target_include_directories(staircase PRIVATE ${SPQR_INCLUDE_DIR})
target_link_libraries(staircase PRIVATE ${SPQR_LIBRARY} ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
