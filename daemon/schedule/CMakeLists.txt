# The schedule state machine of [D2]: pure logic over kinematics/ (no LCM, no threads).
add_library(stewart_schedule STATIC capture_mode.cpp passive_capture.cpp schedule_runner.cpp steady_window.cpp watchdog.cpp dry_run.cpp)
target_include_directories(stewart_schedule PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_schedule PUBLIC stewart_kinematics)
stewart_target_defaults(stewart_schedule)
