configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.hpp @ONLY)

add_library(rodflow_jobrunner
  # io/: file formats (HDF5 checkpoints and output, task and campaign files,
  # the results CSV, the canonical JSON of parameters, the report's HTML).
  io/text.cpp
  io/json_writer.cpp
  io/params_codec.cpp
  io/h5_archive.cpp
  io/task_files.cpp
  io/campaign_files.cpp
  io/campaign_data.cpp
  io/network_fs.cpp
  io/snapshot_export.cpp
  io/html.cpp
  io/toml_reader.cpp
  # campaign/: services on the store and on results (queue, ETA, grid and
  # fits, aggregate, refine, results exchange, report data and page).
  campaign/vocabulary.cpp
  campaign/cost_model.cpp
  campaign/eta.cpp
  campaign/queue.cpp
  campaign/exchange.cpp
  campaign/result_grid.cpp
  campaign/fit_settings.cpp
  campaign/aggregate.cpp
  campaign/refine.cpp
  campaign/error_windows.cpp
  campaign/report_data.cpp
  campaign/report_page.cpp
  campaign/study.cpp
  campaign/study_refine.cpp
  campaign/study_summary.cpp
  # exec/: running tasks and programs (runner, run, worker, run-task, Slurm,
  # the plot script, child processes, signals).
  exec/process.cpp
  exec/signals.cpp
  exec/task_runner.cpp
  exec/result_row.cpp
  exec/foreground.cpp
  exec/worker.cpp
  exec/run_task.cpp
  exec/slurm.cpp
  exec/plot_script.cpp
  exec/report_writer.cpp
  exec/study_runner.cpp
  # cli/: the commands, each with its own options, checks and help.
  cli/checks.cpp
  cli/command.cpp
  cli/spelling.cpp
  cli/run_options.cpp
  cli/fit_options.cpp
  cli/run_command.cpp
  cli/queue_commands.cpp
  cli/worker_command.cpp
  cli/aggregate_command.cpp
  cli/plot_command.cpp
  cli/vocabulary_commands.cpp
  cli/report_command.cpp
  cli/exchange_commands.cpp
  cli/output_commands.cpp
  cli/refine_command.cpp
  cli/slurm_commands.cpp
  cli/campaign_file.cpp
  cli/campaign_commands.cpp
)
add_library(rodflow::jobrunner ALIAS rodflow_jobrunner)
target_include_directories(rodflow_jobrunner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rodflow_jobrunner PUBLIC rodflow::engine rodflow::db CLI11::CLI11
  spdlog::spdlog HDF5::HDF5 nlohmann_json::nlohmann_json)

add_executable(rodflow main.cpp)
target_link_libraries(rodflow PRIVATE rodflow::jobrunner)
