add_executable(staircase_cli main.cpp run_command.cpp bench_command.cpp keys_command.cpp displacements_command.cpp)
set_target_properties(staircase_cli PROPERTIES OUTPUT_NAME staircase)
target_link_libraries(staircase_cli PRIVATE staircase staircase_options CLI11::CLI11)
