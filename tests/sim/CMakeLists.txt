stewart_add_test(test_sim LABELS unit SOURCES test_actuator.cpp test_controller.cpp test_truth.cpp LIBS stewart_sim)
