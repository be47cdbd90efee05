file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE staircase staircase_options staircase_scenarios benchmark::benchmark_main)
endforeach()

# The SEM solver candidates: SuiteSparse's UMFPACK (and KLU) through Eigen's wrappers.
foreach(lib umfpack cholmod)
  find_library(SUITESPARSE_${lib}_LIBRARY ${lib} REQUIRED)
  target_link_libraries(sem_solver_bench PRIVATE ${SUITESPARSE_${lib}_LIBRARY})
endforeach()
target_link_libraries(sem_solver_bench PRIVATE staircase_suitesparse)
