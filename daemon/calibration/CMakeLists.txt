# [D2] calibration loop pieces without LCM: the fsync'ed sample journal and the
# identification job (its thread, hold-out gate and report).
add_library(stewart_calibration STATIC calibration_job.cpp identification_job.cpp journal.cpp session_files.cpp
            session_lock.cpp)
target_include_directories(stewart_calibration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_calibration PUBLIC stewart_schedule stewart_kinematics stewart_common_json nlohmann_json::nlohmann_json
                      spdlog::spdlog Threads::Threads)
stewart_target_defaults(stewart_calibration)
