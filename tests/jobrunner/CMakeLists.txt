# The job runner (jobrunner/), one folder per layer; every test links the
# whole job runner library.
function(rodflow_jobrunner_test source)
  rodflow_test(${source} LINK rodflow::jobrunner ${ARGN})
endfunction()

# campaign: the cost model, refine's plan, aggregate's seed calibration;
# campaign files read into a study (issue 30).
rodflow_jobrunner_test(campaign/test_campaign_tools)
rodflow_jobrunner_test(campaign/test_campaign_study)
# The queue's operations (submit's expansion, queueing twice, results).
rodflow_jobrunner_test(campaign/test_campaign_queue)
# The vocabulary as the store gets it (quantity and results columns).
rodflow_jobrunner_test(campaign/test_vocabulary)

# cli: one spelling per option, did-you-mean.
rodflow_jobrunner_test(cli/test_spelling)

# io: the Slurm path's per-task files; the task's HDF5 files (bit-identical
# rod resume, task binding, OS errors) and a frictional run's checkpoint
# through them; params JSON through nlohmann-json (frozen task hashes, round
# trip, escapes); the report page's encoders.
rodflow_jobrunner_test(io/test_campaign_files)
rodflow_jobrunner_test(io/test_task_files)
rodflow_jobrunner_test(io/test_friction_task_files)
rodflow_jobrunner_test(io/test_params_codec)
rodflow_jobrunner_test(io/test_report)
# The exported-results CSV: quoting, read back and re-exported unchanged.
rodflow_jobrunner_test(io/test_campaign_data)
# The JSON writer read back by nlohmann-json.
rodflow_jobrunner_test(io/test_json_writer)

# exec: `slurm submit` against a stand-in sbatch (array scripts, task lists,
# the store's hand-over).
rodflow_jobrunner_test(exec/test_slurm)
