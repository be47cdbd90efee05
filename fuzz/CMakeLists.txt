# libFuzzer targets of the readers (STAIRCASE_FUZZ, Clang only): each takes arbitrary bytes, must
# refuse what is bad with core::InputError (or std::invalid_argument, exit 2 in the CLI) and never
# crash, hang or leak. scripts/run-fuzzers.sh builds and runs them on the corpus in fuzz/corpus.
foreach(target experiment_reader sample_reader lammps_reader checkpoint_reader)
  add_executable(${target}_fuzz ${target}_fuzz.cpp)
  target_link_libraries(${target}_fuzz PRIVATE staircase staircase_options)
  target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
