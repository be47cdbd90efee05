find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per label, each label saying what its tests cost: unit (milliseconds to seconds,
# no process started), cli (end-to-end runs of the executable), validation (closed-form and
# physical checks, minutes in all), slow (longer checks, not in the README's test command). Files
# are found by folder so that adding a test is adding a file.
function(staircase_test_suite name label)
  file(GLOB_RECURSE files CONFIGURE_DEPENDS ${ARGN})
  if(NOT files)
    return()
  endif()
  add_executable(${name} ${files})
  target_link_libraries(${name} PRIVATE staircase staircase_options staircase_scenarios GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE STAIRCASE_CLI_PATH="$<TARGET_FILE:staircase_cli>"
                                             STAIRCASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} staircase_cli)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

staircase_test_suite(staircase_unit_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
staircase_test_suite(staircase_cli_tests cli ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cpp)
staircase_test_suite(staircase_validation_tests validation ${CMAKE_CURRENT_SOURCE_DIR}/validation/*_test.cpp)
staircase_test_suite(staircase_slow_tests slow ${CMAKE_CURRENT_SOURCE_DIR}/slow/*_test.cpp)

# The installed library from an outside project (find_package), and the installed CLI.
add_test(NAME Install.FindPackageBuildsAndRunsAConsumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install-test)
set_tests_properties(Install.FindPackageBuildsAndRunsAConsumer PROPERTIES LABELS validation TIMEOUT 300)
