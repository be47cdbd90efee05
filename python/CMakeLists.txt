# The Python module `staircase` (pybind11) for Debian's /usr/bin/python3, with numpy at run time.
pybind11_add_module(staircase_python NO_EXTRAS module.cpp bind_run.cpp bind_sample.cpp bind_statics.cpp)
set_target_properties(staircase_python PROPERTIES OUTPUT_NAME staircase)
target_link_libraries(staircase_python PRIVATE staircase::staircase staircase_options)

# Installed where that interpreter looks under the prefix (/usr/local/lib/python3.N/dist-packages on Debian).
set(STAIRCASE_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python3.${Python3_VERSION_MINOR}/dist-packages
    CACHE STRING "Where cmake --install puts the Python module, relative to the prefix")
install(TARGETS staircase_python LIBRARY DESTINATION ${STAIRCASE_PYTHON_INSTALL_DIR})

# pytest on the module as built, beside the CLI it is compared with (python/tests).
if(STAIRCASE_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, scipy" RESULT_VARIABLE STAIRCASE_PYTEST_MISSING
                  OUTPUT_QUIET ERROR_QUIET)
  if(STAIRCASE_PYTEST_MISSING EQUAL 0)
    add_test(NAME Python.Bindings
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(Python.Bindings PROPERTIES LABELS "unit;python"
                         ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=$<TARGET_FILE_DIR:staircase_python>;STAIRCASE_CLI=$<TARGET_FILE:staircase_cli>")
  else()
    message(STATUS "staircase: the Python tests need python3-pytest and python3-scipy")
  endif()
endif()
