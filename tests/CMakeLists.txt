include(GoogleTest)

# The tests mirror the source tree: engine/<area>/, db/ and jobrunner/<layer>/
# hold one GoogleTest file per component (label "unit"); integration/ holds
# the shell scripts that drive the CLI end to end (label "integration");
# support/ the helpers the unit tests share (#include "support/..."), data/
# their fixed inputs. Long physics validations carry the label "slow", the
# stability stress tests "stress" and the clang-tidy check "lint": all three
# are left out of the default run (scripts/test.sh); run them with
# `ctest -L slow`, `ctest -L stress`, `ctest -L lint`.
#
# Wherever its source lives, every test executable is built in and runs
# from this folder of the build (build/tests/).
set(RODFLOW_TEST_BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR})

add_library(rodflow_test_support INTERFACE)
add_library(rodflow::test_support ALIAS rodflow_test_support)
target_include_directories(rodflow_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

# rodflow_test(<folder/test_name> LINK <targets>... [LABEL <label>]
#              [TIMEOUT <s>] [NO_PRETTY_VALUES])
# One executable, test_name, from <folder/test_name>.cpp of the calling
# directory, linked with GoogleTest's main; its tests are discovered under
# their GoogleTest names, labelled "unit" unless LABEL says otherwise.
function(rodflow_test source)
  cmake_parse_arguments(T "NO_PRETTY_VALUES" "LABEL;TIMEOUT" "LINK" ${ARGN})
  get_filename_component(name ${source} NAME)
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  add_executable(${name} ${source}.cpp)
  target_link_libraries(${name} PRIVATE ${T_LINK} rodflow::test_support GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${RODFLOW_TEST_BINARY_DIR})
  set(props LABELS ${T_LABEL})
  if(T_TIMEOUT)
    list(APPEND props TIMEOUT ${T_TIMEOUT})
  endif()
  set(pretty)
  if(T_NO_PRETTY_VALUES)
    set(pretty NO_PRETTY_VALUES)
  endif()
  gtest_discover_tests(${name} ${pretty} WORKING_DIRECTORY ${RODFLOW_TEST_BINARY_DIR}
    PROPERTIES ${props} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(engine)
add_subdirectory(db)
add_subdirectory(jobrunner)
add_subdirectory(integration)

# The report's verdict tests and the systematics table on made-up databases
# (scripts/test_report_rules.py; Debian's python3 with numpy).
add_test(NAME report_rules COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/test_report_rules.py)
set_tests_properties(report_rules PROPERTIES LABELS unit TIMEOUT 120)

# clang-tidy with the checks of .clang-tidy (bugs, not style) over the
# project's .cpp files, any finding a failure (scripts/check_tidy.sh, on this
# build's compile_commands.json; Debian's clang-tidy). 10 to 20 minutes on 2
# cores, so label lint, not in the default run: `ctest -L lint`.
add_test(NAME clang_tidy COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_tidy.sh ${PROJECT_BINARY_DIR})
set_tests_properties(clang_tidy PROPERTIES LABELS lint TIMEOUT 3600)
