# The DEM engine (engine/), one folder per area; every test links the engine
# only.
function(rodflow_engine_test source)
  rodflow_test(${source} LINK rodflow::engine ${ARGN})
endfunction()

# geometry: segment distance, the sheared periodic box.
rodflow_engine_test(geometry/test_segment_distance)

# contact: the normal and tangential laws through the full time stepper.
rodflow_engine_test(contact/test_collisions)
rodflow_engine_test(contact/test_tangential_contact)
# The dashpot from each pair's reduced mass (damping_mass = pair) against the mean particles'.
rodflow_engine_test(contact/test_pair_damping)

# integrate: conservation laws and exact solutions of the time stepper.
rodflow_engine_test(integrate/test_conservation)
# The box control in y (integrate/box_control.hpp): its feedback law and state.
rodflow_engine_test(integrate/test_box_control)

# kernel: the production pair kernels against the reference loop, the
# threads' load balance.
rodflow_engine_test(kernel/test_pair_kernel)
rodflow_engine_test(kernel/test_friction_kernel)
rodflow_engine_test(kernel/test_load_balance)

# neighbor: the Verlet list and Lees-Edwards images against all pairs.
rodflow_engine_test(neighbor/test_neighbor_list)

# observe: stress, dissipation, orientation, averages and fits.
rodflow_engine_test(observe/test_block_average)
rodflow_engine_test(observe/test_quantities)
rodflow_engine_test(observe/test_power_law_fit)
rodflow_engine_test(observe/test_dissipation_map)
rodflow_engine_test(observe/test_orientation)
rodflow_engine_test(observe/test_steady_state)
rodflow_engine_test(observe/test_virial)
rodflow_engine_test(observe/test_power_balance)

# sim: the run protocol and its parameters.
rodflow_engine_test(sim/test_shear_run)
rodflow_engine_test(sim/test_run_parameters)
rodflow_engine_test(sim/test_shortcuts)
# Long physics validations (label "slow": ctest -L slow).
rodflow_engine_test(sim/test_slow_validation LABEL slow TIMEOUT 1800)
# Stability stress tests over the corners of the parameter space (label
# "stress", not in the default run): ctest -L stress.
rodflow_engine_test(sim/test_stress LABEL stress TIMEOUT 1200 NO_PRETTY_VALUES)

# system: exact continuation through the checkpoint archive.
rodflow_engine_test(system/test_checkpoint)
