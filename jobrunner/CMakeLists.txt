configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.hpp @ONLY)

add_library(rodflow_jobrunner
  # io/: file formats (HDF5 checkpoints and output, task and campaign files,
  # the results CSV, the canonical JSON of parameters).
  io/json_writer.cpp
  io/params_codec.cpp
  io/h5_archive.cpp
  io/task_files.cpp
  io/campaign_files.cpp
  io/campaign_data.cpp
  io/network_fs.cpp
  io/snapshot_export.cpp
  # campaign/: services on the store (queue, grid and fits, refine, costs).
  campaign/vocabulary.cpp
  campaign/cost_model.cpp
  campaign/queue.cpp
  campaign/result_grid.cpp
  campaign/refine.cpp
  campaign/error_windows.cpp
  # exec/: running tasks (runner, worker, run-task, Slurm, child processes).
  exec/process.cpp
  exec/task_runner.cpp
  exec/result_row.cpp
  exec/worker.cpp
  exec/run_task.cpp
  exec/slurm.cpp
  exec/plot_script.cpp
  # cli/: the commands, their options and checks.
  cli/checks.cpp
  cli/run_options.cpp
  cli/report_command.cpp
)
add_library(rodflow::jobrunner ALIAS rodflow_jobrunner)
target_include_directories(rodflow_jobrunner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rodflow_jobrunner PUBLIC rodflow::engine rodflow::db CLI11::CLI11
  spdlog::spdlog HDF5::HDF5 nlohmann_json::nlohmann_json)
# cli/report_command.cpp reads a snapshot of the database with SQLite's own API
# (the backup, and the results' columns by name).
find_package(SQLite3 REQUIRED)
target_link_libraries(rodflow_jobrunner PRIVATE SQLite::SQLite3)

add_executable(rodflow main.cpp)
target_link_libraries(rodflow PRIVATE rodflow::jobrunner)
