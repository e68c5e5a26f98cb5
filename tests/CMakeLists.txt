include(GoogleTest)

# One executable per component test file; label "unit" or "integration".
# Long physics validations carry the label "slow" and are excluded from the
# default run (scripts/test.sh); run them with `ctest -L slow`.
function(rodflow_unit_test name)
  add_executable(${name} unit/${name}.cpp)
  target_link_libraries(${name} PRIVATE rodflow::engine GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endfunction()

rodflow_unit_test(test_segment_distance)
rodflow_unit_test(test_collisions)
rodflow_unit_test(test_conservation)
rodflow_unit_test(test_neighbor_list)
rodflow_unit_test(test_block_average)
rodflow_unit_test(test_shear_run)
rodflow_unit_test(test_quantities)
rodflow_unit_test(test_run_parameters)

add_executable(test_store unit/test_store.cpp)
target_link_libraries(test_store PRIVATE rodflow::db SQLite::SQLite3 GTest::gtest_main)
gtest_discover_tests(test_store PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(test_slow_validation unit/test_slow_validation.cpp)
target_link_libraries(test_slow_validation PRIVATE rodflow::engine GTest::gtest_main)
gtest_discover_tests(test_slow_validation PROPERTIES LABELS slow TIMEOUT 1800 DISCOVERY_TIMEOUT 60)

add_test(NAME cli_run COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/cli_run.sh $<TARGET_FILE:rodflow>)
set_tests_properties(cli_run PROPERTIES LABELS integration TIMEOUT 300)
rodflow_unit_test(test_checkpoint)
add_test(NAME job_service COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/job_service.sh $<TARGET_FILE:rodflow>)
set_tests_properties(job_service PROPERTIES LABELS integration TIMEOUT 600)
rodflow_unit_test(test_power_law_fit)
add_test(NAME aggregate_plot COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/aggregate_plot.sh $<TARGET_FILE:rodflow>)
set_tests_properties(aggregate_plot PROPERTIES LABELS integration TIMEOUT 600)
rodflow_unit_test(test_dissipation_map)
rodflow_unit_test(test_orientation)
rodflow_unit_test(test_steady_state)
rodflow_unit_test(test_shortcuts)
rodflow_unit_test(test_pair_kernel)
rodflow_unit_test(test_load_balance)
rodflow_unit_test(test_virial)
rodflow_unit_test(test_power_balance)
rodflow_unit_test(test_tangential_contact)
rodflow_unit_test(test_friction_kernel)

# Stability stress tests over the corners of the parameter space (label
# "stress", not in the default run): ctest -L stress.
add_executable(test_stress unit/test_stress.cpp)
target_link_libraries(test_stress PRIVATE rodflow::engine GTest::gtest_main)
gtest_discover_tests(test_stress NO_PRETTY_VALUES PROPERTIES LABELS stress TIMEOUT 1200
  DISCOVERY_TIMEOUT 60)

# The job runner's campaign tools (cost model, exported-results CSV).
add_executable(test_campaign_tools unit/test_campaign_tools.cpp)
target_link_libraries(test_campaign_tools PRIVATE rodflow::jobrunner GTest::gtest_main)
gtest_discover_tests(test_campaign_tools PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The Slurm path against a real single-node Slurm that the test starts and
# stops itself (as root, with Debian's slurm-wlm and munge); exit 77 skips.
add_test(NAME slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/slurm.sh $<TARGET_FILE:rodflow>)
set_tests_properties(slurm PROPERTIES LABELS integration TIMEOUT 300 SKIP_RETURN_CODE 77)

add_executable(test_campaign_files unit/test_campaign_files.cpp)
target_link_libraries(test_campaign_files PRIVATE rodflow::jobrunner GTest::gtest_main)
gtest_discover_tests(test_campaign_files PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Failure handling: odd flags, a locked database, a crash loop (issue 13).
add_test(NAME reliability COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/reliability.sh $<TARGET_FILE:rodflow>)
set_tests_properties(reliability PROPERTIES LABELS integration TIMEOUT 300)

# The task's HDF5 files: bit-identical rod resume, task binding, OS errors.
add_executable(test_task_files unit/test_task_files.cpp)
target_link_libraries(test_task_files PRIVATE rodflow::jobrunner GTest::gtest_main)
gtest_discover_tests(test_task_files PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
# A frictional run's checkpoint through the task's HDF5 files.
add_executable(test_friction_task_files unit/test_friction_task_files.cpp)
target_link_libraries(test_friction_task_files PRIVATE rodflow::jobrunner GTest::gtest_main)
gtest_discover_tests(test_friction_task_files PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# A workdir reused by another campaign, a full disk (a tmpfs, as root; 77
# skips), a read-only task directory.
foreach(t reused_workdir full_disk readonly_taskdir schema_upgrade)
  add_test(NAME ${t} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/${t}.sh $<TARGET_FILE:rodflow>)
  set_tests_properties(${t} PROPERTIES LABELS integration TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()

# Chaos: many workers, random SIGKILLs, every task exactly once and the
# results of a calm run (label slow: ctest -L slow).
add_test(NAME chaos COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/chaos.sh $<TARGET_FILE:rodflow>)
set_tests_properties(chaos PROPERTIES LABELS slow TIMEOUT 1200)

# Params JSON through nlohmann-json: frozen task hashes, round trip, escapes.
add_executable(test_params_codec unit/test_params_codec.cpp)
target_link_libraries(test_params_codec PRIVATE rodflow::jobrunner GTest::gtest_main)
gtest_discover_tests(test_params_codec PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# rodflow error-windows on a small run's output.h5: table, CSV, bad input.
add_test(NAME error_windows COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/error_windows.sh $<TARGET_FILE:rodflow>)
set_tests_properties(error_windows PROPERTIES LABELS integration TIMEOUT 300)
# Snapshots: run --snapshot-strain, export-snapshot, read back by ASE and
# meshio (Debian's /usr/bin/python3; 77 skips without them).
add_test(NAME export_snapshot COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/export_snapshot.sh $<TARGET_FILE:rodflow>)
set_tests_properties(export_snapshot PROPERTIES LABELS integration TIMEOUT 300 SKIP_RETURN_CODE 77)

# `rodflow report`: the page's encoders (unit), and the page of a small real
# campaign opened in headless Chromium (Debian's chromium; 77 skips without
# it); the screenshot and the page are kept in report-artifacts/.
add_executable(test_report unit/test_report.cpp)
target_link_libraries(test_report PRIVATE rodflow::jobrunner GTest::gtest_main)
gtest_discover_tests(test_report PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
add_test(NAME report COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/report.sh $<TARGET_FILE:rodflow>
  ${CMAKE_CURRENT_BINARY_DIR}/report-artifacts)
set_tests_properties(report PROPERTIES LABELS integration TIMEOUT 300 SKIP_RETURN_CODE 77)

# The report's verdict tests and the systematics table on made-up databases
# (scripts/test_report_rules.py; Debian's python3 with numpy).
add_test(NAME report_rules COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/test_report_rules.py)
set_tests_properties(report_rules PROPERTIES LABELS unit TIMEOUT 120)

# A newcomer's first hour: the quick start (docs/guide/quickstart.md) run as
# written, and each fall of the first hour refused or explained.
add_test(NAME quickstart COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/quickstart.sh $<TARGET_FILE:rodflow>)
set_tests_properties(quickstart PROPERTIES LABELS integration TIMEOUT 600)
add_test(NAME newcomer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/newcomer.sh $<TARGET_FILE:rodflow>)
set_tests_properties(newcomer PROPERTIES LABELS integration TIMEOUT 300)
add_executable(test_spelling unit/test_spelling.cpp)
target_link_libraries(test_spelling PRIVATE rodflow::jobrunner GTest::gtest_main)
gtest_discover_tests(test_spelling PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Campaign files (issue 30): the TOML reader, a campaign file read into a
# study (a block gives its submit's task hashes), the wall time on N workers.
add_executable(test_campaign_study unit/test_campaign_study.cpp)
target_link_libraries(test_campaign_study PRIVATE rodflow::jobrunner GTest::gtest_main)
gtest_discover_tests(test_campaign_study PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# `rodflow campaign` end to end: the paper's campaign file against the
# committed data (every task hash), bad files refused, a tiny study run by
# `campaign run` (twice = once, killed and resumed, status, report).
add_test(NAME campaign_file COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/campaign_file.sh $<TARGET_FILE:rodflow>)
set_tests_properties(campaign_file PROPERTIES LABELS integration TIMEOUT 300)
# Friction downstream: submit --friction sweeps, results, aggregate per (Q, mu_p), export/import,
# report and plot.
add_test(NAME friction_study COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/friction_study.sh $<TARGET_FILE:rodflow>)
set_tests_properties(friction_study PROPERTIES LABELS integration TIMEOUT 300)

# A chain's child whose parent's state is missing recomputes it, never a
# fresh packing (issue 28, floor 2c).
add_test(NAME recompute_parent COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/recompute_parent.sh $<TARGET_FILE:rodflow>)
set_tests_properties(recompute_parent PROPERTIES LABELS integration TIMEOUT 300)

# The box control in y (integrate/box_control.hpp): its feedback law and state.
rodflow_unit_test(test_box_control)
