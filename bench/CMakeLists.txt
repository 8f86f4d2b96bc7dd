# Benchmarks: separate executables in build/bin/, run by hand (never timed assertions in tests).
add_executable(bench_kinematics bench_kinematics.cpp)
target_link_libraries(bench_kinematics PRIVATE stewart_kinematics)
target_compile_definitions(bench_kinematics PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
stewart_target_defaults(bench_kinematics)

# [V1] ring-coded targets: detection and tracking speed.
add_executable(bench_targets bench_targets.cpp)
target_link_libraries(bench_targets PRIVATE stewart_vision)
stewart_target_defaults(bench_targets)
