add_library(rodflow_engine
  system/particles.cpp
  system/thread_placement.cpp
  neighbor/verlet_list.cpp
  sim/simulation.cpp
  kernel/dispatch.cpp
  kernel/pair_team.cpp
  kernel/avx512.cpp
  sim/packing.cpp
  sim/shear_run.cpp
  sim/preparation.cpp
  sim/stopping_rule.cpp
  sim/run_observers.cpp
  sim/run_parameters.cpp
  observe/block_average.cpp
  observe/window_check.cpp
  observe/steady_state.cpp
  observe/orientation.cpp
  observe/power_law_fit.cpp
  observe/dissipation_map.cpp
)
add_library(rodflow::engine ALIAS rodflow_engine)
target_include_directories(rodflow_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rodflow_engine PUBLIC Eigen3::Eigen)

# Threads of one step (--threads): OpenMP from the compiler (GCC's libgomp).
# Without it the pragmas are ignored and every step runs on one core.
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(rodflow_engine PUBLIC OpenMP::OpenMP_CXX)
endif()

# The AVX-512 pair kernel: this one file is compiled for AVX-512F/DQ/VL and
# chosen at run time only on CPUs that have them; the rest of the program
# stays generic x86-64. -DRODFLOW_AVX512=OFF leaves it out (scalar kernel only).
option(RODFLOW_AVX512 "Build the AVX-512 pair kernel (run-time dispatch)" ON)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mavx512f -mavx512dq -mavx512vl" RODFLOW_COMPILER_AVX512)
if(RODFLOW_AVX512 AND RODFLOW_COMPILER_AVX512)
  set_source_files_properties(kernel/avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl"
    COMPILE_DEFINITIONS RODFLOW_HAVE_AVX512)
endif()
