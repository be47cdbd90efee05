add_executable(staircase_cli main.cpp run_command.cpp bench_command.cpp keys_command.cpp displacements_command.cpp
  ensemble_command.cpp ensemble_display.cpp sample_process.cpp task_farm.cpp statistics_command.cpp scaling_command.cpp
  report_command.cpp reproduce_command.cpp study_files.cpp)
set_target_properties(staircase_cli PROPERTIES OUTPUT_NAME staircase)
target_link_libraries(staircase_cli PRIVATE staircase staircase_options CLI11::CLI11 PkgConfig::TOMLPLUSPLUS)
# The source tree, where `staircase report` and `reproduce` look last for scripts/ and studies/.
target_compile_definitions(staircase_cli PRIVATE STAIRCASE_SOURCE_TREE="${PROJECT_SOURCE_DIR}")
# MPI (OpenMPI from Debian) is optional: without it `staircase ensemble` runs on one machine only.
if(MPI_CXX_FOUND)
  target_sources(staircase_cli PRIVATE mpi_task_farm.cpp)
  target_compile_definitions(staircase_cli PRIVATE STAIRCASE_WITH_MPI)
  target_link_libraries(staircase_cli PRIVATE MPI::MPI_CXX)
endif()
