# sim/: the simulated rig of [E1] — true geometry, controller (this file's library);
# the stewart-sim executable (LCM, rendered cameras) joins once [D1]/[V1] are merged.
add_library(stewart_sim STATIC actuator.cpp controller.cpp truth.cpp)
target_include_directories(stewart_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_sim PUBLIC stewart_kinematics)
stewart_target_defaults(stewart_sim)
