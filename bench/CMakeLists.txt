
# [V1] ring-coded targets: detection and tracking speed.
add_executable(bench_targets bench_targets.cpp)
target_link_libraries(bench_targets PRIVATE stewart_vision)
stewart_target_defaults(bench_targets)
