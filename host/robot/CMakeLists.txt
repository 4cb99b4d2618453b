# gait_robot: the one robot description — the URDF read once with urdfdom (revolute joints with their
# limits and axes, and the multibody tree for the dynamics), the servo map (URDF joint <-> Dynamixel ID,
# direction, zero offset, limb), the legs, soles and mirror map built from both, and the one place where
# joint angles become AX-12A servo units and back.
add_library(gait_robot STATIC src/robot_model.cpp src/multibody.cpp src/servo_map.cpp src/robot.cpp)
target_include_directories(gait_robot PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(gait_robot PUBLIC gait_common gait_dynamics Eigen3::Eigen PRIVATE urdfdom::urdfdom_model gait_host_warnings)
