# kinematics/: the mathematics (Eigen) and its geometry files (through common/'s YAML helpers) — no vision,
# LCM or threads.
add_library(stewart_kinematics STATIC
  accuracy.cpp
  dataset.cpp
  forward_kinematics.cpp
  geometry.cpp
  geometry_yaml.cpp
  chi2.cpp
  error_model.cpp
  holdout.cpp
  identification.cpp
  model_check.cpp
  inverse_kinematics.cpp
  jacobians.cpp
  least_squares.cpp
  pose.cpp
  pose_average.cpp
  pose_design.cpp
  pose_set.cpp
  reachable_poses.cpp
  safety_envelope.cpp
  safety_envelope_yaml.cpp
  robust_loss.cpp
  schedule_io.cpp
  simulation.cpp
  synthetic_rig.cpp
  true_accuracy.cpp
  workspace.cpp
)
target_include_directories(stewart_kinematics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_kinematics PUBLIC stewart_common Eigen3::Eigen)
stewart_target_defaults(stewart_kinematics)
