add_library(rodflow_engine
  system/particles.cpp
  neighbor/verlet_list.cpp
  sim/simulation.cpp
  sim/packing.cpp
  sim/shear_run.cpp
  observe/block_average.cpp
  observe/steady_state.cpp
  observe/orientation.cpp
  observe/power_law_fit.cpp
  observe/dissipation_map.cpp
)
add_library(rodflow::engine ALIAS rodflow_engine)
target_include_directories(rodflow_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rodflow_engine PUBLIC Eigen3::Eigen)
