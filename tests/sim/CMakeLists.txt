stewart_add_test(test_sim LABELS unit SOURCES test_actuator.cpp test_controller.cpp test_truth.cpp LIBS stewart_sim)
# [E1] stewart-sim: rendered cameras through the [V1] detector and [V2] pose measurement.
stewart_add_test(test_sim_render LABELS integration SOURCES test_sim_render.cpp LIBS stewart_sim_run)
# [E1] stewart-sim run loop and executable (capturing transport and LCM log files; no network).
stewart_add_test(test_sim_run SANITIZE LABELS integration SOURCES test_sim_run.cpp LIBS stewart_sim_run DEPENDS stewart-sim)
# stewart-sim's network safety decisions (ttl=0 / ttl > 0) and the facts read from the running namespace.
stewart_add_test(test_sim_net_safety LABELS unit SOURCES test_net_safety.cpp LIBS stewart_sim_run)
