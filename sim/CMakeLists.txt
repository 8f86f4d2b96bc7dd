# sim/: the simulated rig of [E1] (sim/README.md).
#   stewart_sim      true geometry, controller, scene, cameras (kinematics + vision; no LCM)
#   stewart_sim_run  the run loop and its transports (LCM, LCM log)
#   stewart-sim      the executable
find_package(spdlog REQUIRED)
add_library(stewart_sim STATIC actuator.cpp controller.cpp truth.cpp scene.cpp render.cpp)
target_include_directories(stewart_sim PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(stewart_sim PUBLIC stewart_kinematics stewart_vision Threads::Threads)
stewart_target_defaults(stewart_sim)

add_library(stewart_sim_run STATIC simulator.cpp net_safety.cpp)
target_link_libraries(stewart_sim_run PUBLIC stewart_sim stewart_lcmtypes spdlog::spdlog)
add_dependencies(stewart_sim_run stewart_lcmtypes_gen)
stewart_target_defaults(stewart_sim_run)

add_executable(stewart-sim main.cpp)
target_link_libraries(stewart-sim PRIVATE stewart_sim_run CLI11::CLI11)
stewart_target_defaults(stewart-sim)
