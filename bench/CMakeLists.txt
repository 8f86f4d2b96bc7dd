# Benchmarks: separate executables in build/bin/, run by hand (never timed assertions in tests).
add_executable(bench_kinematics bench_kinematics.cpp)
target_link_libraries(bench_kinematics PRIVATE stewart_kinematics)
target_compile_definitions(bench_kinematics PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
stewart_target_defaults(bench_kinematics)

# [V1] ring-coded targets: detection and tracking speed.
add_executable(bench_targets bench_targets.cpp)
target_link_libraries(bench_targets PRIVATE stewart_vision)
stewart_target_defaults(bench_targets)
# [V2] triangulation + clusters + frames + pose for 12 targets (acceptance: <= 0.2 ms).
add_executable(bench_stereo_pose bench_stereo_pose.cpp ${PROJECT_SOURCE_DIR}/tests/vision/stereo/reference_scene.cpp
  ${PROJECT_SOURCE_DIR}/tests/vision/stereo/allocation_count.cpp)
target_include_directories(bench_stereo_pose PRIVATE ${PROJECT_SOURCE_DIR}/tests/vision/stereo)
target_compile_definitions(bench_stereo_pose PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_stereo_pose PRIVATE stewart_sim)
stewart_target_defaults(bench_stereo_pose)
# bench_daemon: stewart-calibd latency / drops / sustained rate / RSS over udpm (run inside scripts/netns-run),
# with the stand-in dots rig of the tests (tests/fixtures/dots_rig: built with the tests).
if(TARGET stewart_dots_rig)
  add_executable(bench_daemon bench_daemon.cpp)
  target_link_libraries(bench_daemon PRIVATE stewart_dots_rig CLI11::CLI11)
  stewart_target_defaults(bench_daemon)
endif()
# [E1] stewart-sim: rendering time of one stereo pair (goal <= 20 ms).
if(TARGET stewart_sim_run)
  add_executable(bench_sim bench_sim.cpp)
  target_link_libraries(bench_sim PRIVATE stewart_sim_run)
  target_compile_definitions(bench_sim PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  stewart_target_defaults(bench_sim)
  # [E2] bb_T_ee (Eq. 15): its error against the scene's truth by the number of frames averaged.
  add_executable(bench_bb_t_ee bench_bb_t_ee.cpp)
  target_link_libraries(bench_bb_t_ee PRIVATE stewart_sim_run)
  target_compile_definitions(bench_bb_t_ee PRIVATE STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  stewart_target_defaults(bench_bb_t_ee)
endif()
# [R1] item 5: synthetic datasets of 10^4..10^6 rows for bench_identify_sizes.sh (peak RSS and time of `stewart identify`).
add_executable(make_dataset make_dataset.cpp)
target_link_libraries(make_dataset PRIVATE stewart_kinematics)
target_compile_definitions(make_dataset PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
stewart_target_defaults(make_dataset)
# [V3] foreign targets: every N_true under every other N_read, 0-80 deg, both polarities, auto polarity, JPEG.
add_executable(sweep_foreign_targets sweep_foreign_targets.cpp)
target_include_directories(sweep_foreign_targets PRIVATE ${PROJECT_SOURCE_DIR}/tests/vision/targets)
target_link_libraries(sweep_foreign_targets PRIVATE stewart_vision)
stewart_target_defaults(sweep_foreign_targets)
# [V3] item 4: the replay's log reader, mapped vs LCM's (ms per event, GB/s).
add_executable(bench_log_reader bench_log_reader.cpp)
target_link_libraries(bench_log_reader PRIVATE stewart_daemon)
stewart_target_defaults(bench_log_reader)
