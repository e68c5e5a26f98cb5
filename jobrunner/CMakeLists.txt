configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.hpp @ONLY)

add_library(rodflow_jobrunner
  run_command.cpp
  json_writer.cpp
  h5_archive.cpp
  task_files.cpp
  params_codec.cpp
  worker.cpp
  task_runner.cpp
  result_row.cpp
  vocabulary.cpp
  network_fs.cpp
  campaign_files.cpp
  process.cpp
  run_task_command.cpp
  slurm_commands.cpp
  queue_commands.cpp
  aggregate_command.cpp
  plot_command.cpp
  cost_model.cpp
  campaign_data.cpp
  refine_command.cpp
  cli_checks.cpp
  export_snapshot_command.cpp
  error_windows_command.cpp
  report_command.cpp
)
add_library(rodflow::jobrunner ALIAS rodflow_jobrunner)
target_include_directories(rodflow_jobrunner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rodflow_jobrunner PUBLIC rodflow::engine rodflow::db CLI11::CLI11
  spdlog::spdlog HDF5::HDF5 nlohmann_json::nlohmann_json)
# report_command.cpp reads a snapshot of the database with SQLite's own API
# (the backup, and the results' columns by name).
find_package(SQLite3 REQUIRED)
target_link_libraries(rodflow_jobrunner PRIVATE SQLite::SQLite3)

add_executable(rodflow main.cpp)
target_link_libraries(rodflow PRIVATE rodflow::jobrunner)
