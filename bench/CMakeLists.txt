add_executable(rodflow_bench rodflow_bench.cpp)
target_link_libraries(rodflow_bench PRIVATE rodflow::engine)
