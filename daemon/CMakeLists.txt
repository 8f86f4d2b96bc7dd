# daemon/: stewart-calibd — config, LCM I/O, the real-time measurement path (threads,
# queues, status heartbeat), and the measurement stage. Depends on kinematics, vision, lcmtypes.
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
add_subdirectory(schedule)
add_subdirectory(calibration)

# The calibration side (loop, feed, its thread): without LCM — the wire (wire.cpp) converts at the edge.
add_library(stewart_calibration_loop STATIC calibration_feed.cpp calibration_loop.cpp calibration_thread.cpp)
target_include_directories(stewart_calibration_loop PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_calibration_loop PUBLIC stewart_calibration stewart_schedule stewart_kinematics
                      spdlog::spdlog Threads::Threads)
stewart_target_defaults(stewart_calibration_loop)

add_library(stewart_daemon STATIC
  calibd.cpp
  coded_target_stage.cpp
  config.cpp
  daemon.cpp
  detections_wire.cpp
  frame_assembler.cpp
  frame_queue.cpp
  image_decode.cpp
  image_view.cpp
  latency.cpp
  leg_buffer.cpp
  net_check.cpp
  reasons.cpp
  replay.cpp
  log_map.cpp
  log_reader.cpp
  log_stream.cpp
  stage_factory.cpp
  wire.cpp
)
target_include_directories(stewart_daemon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_daemon PUBLIC stewart_calibration_loop stewart_calibration stewart_schedule stewart_vision
                      stewart_kinematics stewart_lcmtypes spdlog::spdlog Threads::Threads PRIVATE CLI11::CLI11)
stewart_target_defaults(stewart_daemon)
add_dependencies(stewart_daemon stewart_lcmtypes_gen)  # generated headers before the first compile

# The body of stewart-calibd is runCalibd() (calibd.hpp), so that a test rig's daemon can register its own
# measurement stages (tests/fixtures/dots_rig: stewart-calibd-testrig).
add_executable(stewart-calibd main.cpp)
target_link_libraries(stewart-calibd PRIVATE stewart_daemon)
stewart_target_defaults(stewart-calibd)

# The operator's console of a bring-up: one command_t to the daemon (docs/bringup.md).
add_executable(stewart-command command_main.cpp)
target_link_libraries(stewart-command PRIVATE stewart_common stewart_lcmtypes CLI11::CLI11)
stewart_target_defaults(stewart-command)
