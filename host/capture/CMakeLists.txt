# gait_capture: motion-capture input — the marker set X_h of the paper (§3.1) read from OpenSim/Motion
# Analysis .trc and binary C3D files, BVH skeletons turned into joint-centre trajectories by forward
# kinematics, NaN-gap handling shared by all of them, and gait events (heel strike, toe off), stride
# cutting and treadmill compensation from foot markers, and the marker-based inverse kinematics onto the
# robot (eq. 18) over host/dynamics' forward kinematics, with joint centres estimated from skin-marker
# clusters where a recording has none, and the whole path from a capture file to a walk on the robot.
add_library(gait_capture STATIC
  src/marker_set.cpp src/trc_reader.cpp src/c3d_reader.cpp src/bvh_reader.cpp src/gait_events.cpp src/ik_result.cpp
  src/marker_ik.cpp
  src/joint_centres.cpp src/capture_walk.cpp src/task_space.cpp)
target_include_directories(gait_capture PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(gait_capture PUBLIC gait_common gait_motion gait_dynamics gait_robot PRIVATE Eigen3::Eigen gait_host_warnings)
