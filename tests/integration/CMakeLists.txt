# End-to-end tests: each script <name>.sh drives the real rodflow executable
# (its first argument), from build/tests/.
#
# rodflow_cli_test(<name> LABEL <label> TIMEOUT <s> [MAY_SKIP] [ARGS <arg>...])
# MAY_SKIP: exit code 77 means skipped (a tool or root is missing).
function(rodflow_cli_test name)
  cmake_parse_arguments(T "MAY_SKIP" "LABEL;TIMEOUT" "ARGS" ${ARGN})
  add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${name}.sh $<TARGET_FILE:rodflow>
    ${T_ARGS} WORKING_DIRECTORY ${RODFLOW_TEST_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES LABELS ${T_LABEL} TIMEOUT ${T_TIMEOUT})
  if(T_MAY_SKIP)
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endfunction()

rodflow_cli_test(cli_run LABEL integration TIMEOUT 300)
rodflow_cli_test(job_service LABEL integration TIMEOUT 600)
rodflow_cli_test(aggregate_plot LABEL integration TIMEOUT 600)

# The Slurm path against a real single-node Slurm that the test starts and
# stops itself (as root, with Debian's slurm-wlm and munge); exit 77 skips.
rodflow_cli_test(slurm LABEL integration TIMEOUT 300 MAY_SKIP)

# Failure handling: odd flags, a locked database, a crash loop (issue 13).
rodflow_cli_test(reliability LABEL integration TIMEOUT 300)

# A workdir reused by another campaign, a full disk (a tmpfs, as root; 77
# skips), a read-only task directory, a database of an older schema.
foreach(t reused_workdir full_disk readonly_taskdir schema_upgrade)
  rodflow_cli_test(${t} LABEL integration TIMEOUT 300 MAY_SKIP)
endforeach()

# Chaos: many workers, random SIGKILLs, every task exactly once and the
# results of a calm run (label slow: ctest -L slow).
rodflow_cli_test(chaos LABEL slow TIMEOUT 1200)

# rodflow error-windows on a small run's output.h5: table, CSV, bad input.
rodflow_cli_test(error_windows LABEL integration TIMEOUT 300)
# Snapshots: run --snapshot-strain, export-snapshot, read back by ASE and
# meshio (Debian's /usr/bin/python3; 77 skips without them).
rodflow_cli_test(export_snapshot LABEL integration TIMEOUT 300 MAY_SKIP)

# `rodflow report`: the page of a small real campaign opened in headless
# Chromium (Debian's chromium; 77 skips without it); the screenshot and the
# page are kept in build/tests/report-artifacts/.
rodflow_cli_test(report LABEL integration TIMEOUT 300 MAY_SKIP
  ARGS ${RODFLOW_TEST_BINARY_DIR}/report-artifacts)

# A newcomer's first hour: the quick start (docs/guide/quickstart.md) run as
# written, and each fall of the first hour refused or explained.
rodflow_cli_test(quickstart LABEL integration TIMEOUT 600)
rodflow_cli_test(newcomer LABEL integration TIMEOUT 300)

# `rodflow campaign` end to end: the paper's campaign file against the
# committed data (every task hash), bad files refused, a tiny study run by
# `campaign run` (twice = once, killed and resumed, status, report).
rodflow_cli_test(campaign_file LABEL integration TIMEOUT 300)
# Friction downstream: submit --friction sweeps, results, aggregate per
# (Q, mu_p), export/import, report and plot.
rodflow_cli_test(friction_study LABEL integration TIMEOUT 300)
# A chain's child whose parent's state is missing recomputes it, never a
# fresh packing (issue 28, floor 2c).
rodflow_cli_test(recompute_parent LABEL integration TIMEOUT 300)
# `campaign run --stop-on-failure / --after-task`, and the campaign file's
# name, axes and protocol at the top of `campaign report`'s page (headless
# Chromium where installed).
rodflow_cli_test(campaign_run_report LABEL integration TIMEOUT 300)
# A campaign file's [refine]: plan shows each curve's error of mu_c, run
# runs refine rounds after the passes until the target or the budget (killed
# and resumed: nothing submitted twice), status shows them.
rodflow_cli_test(campaign_refine LABEL integration TIMEOUT 300)
