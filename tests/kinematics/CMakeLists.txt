stewart_add_test(test_kinematics LABELS unit
  SOURCES
    test_accuracy.cpp
    test_dataset.cpp
    test_forward_kinematics.cpp
    test_geometry.cpp
    test_identification.cpp
    test_error_model.cpp
    test_jacobians.cpp
    test_pose.cpp
    test_pose_average.cpp
    test_pose_design.cpp
    test_pose_set.cpp
    test_robust_identification.cpp
    test_safety_envelope.cpp
    test_schedule_io.cpp
    test_workspace.cpp
  LIBS stewart_kinematics)
