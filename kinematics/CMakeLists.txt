# kinematics/: Eigen (and yaml-cpp for the loaders) only — no vision, LCM or threads.
add_library(stewart_kinematics STATIC
  accuracy.cpp
  atomic_file.cpp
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
  robust_loss.cpp
  schedule_io.cpp
  simulation.cpp
  synthetic_rig.cpp
  true_accuracy.cpp
  workspace.cpp
  yaml_util.cpp
)
target_include_directories(stewart_kinematics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_kinematics PUBLIC Eigen3::Eigen yaml-cpp)
stewart_target_defaults(stewart_kinematics)
