# gait_robot: the robot as the compiler sees it — the URDF's revolute joints with their limits and axes
# (read with urdfdom), the servo map (URDF joint <-> Dynamixel ID, direction, zero offset), and the one
# place where joint angles become AX-12A servo units and back.
add_library(gait_robot STATIC src/robot_model.cpp src/servo_map.cpp src/robot.cpp)
target_include_directories(gait_robot PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(gait_robot PUBLIC gait_common Eigen3::Eigen PRIVATE urdfdom::urdfdom_model gait_host_warnings)
