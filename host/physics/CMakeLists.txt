# gait_physics: the physics check — the robot as a Bullet multibody (double precision) on a floor, the
# simulated AX-12A servos (host/simbus) on its joints, the GS-12 gyro, and the check that plays a gait table
# open loop or through the firmware core on the POSIX board (firmware in the loop).
# Debian's libbullet-dev ships the double-precision build as the *-float64 libraries; its CMake config
# gives relative paths, so the target is spelled out here.
find_library(GAIT_BULLET_DYNAMICS BulletDynamics-float64 REQUIRED)
find_library(GAIT_BULLET_COLLISION BulletCollision-float64 REQUIRED)
find_library(GAIT_BULLET_LINEAR_MATH LinearMath-float64 REQUIRED)
find_path(GAIT_BULLET_INCLUDE_DIR btBulletDynamicsCommon.h PATH_SUFFIXES bullet REQUIRED)
add_library(gait_bullet INTERFACE)
target_include_directories(gait_bullet SYSTEM INTERFACE "${GAIT_BULLET_INCLUDE_DIR}")
target_compile_definitions(gait_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
target_link_libraries(gait_bullet INTERFACE "${GAIT_BULLET_DYNAMICS}" "${GAIT_BULLET_COLLISION}" "${GAIT_BULLET_LINEAR_MATH}")

add_library(gait_physics STATIC src/world.cpp src/servos.cpp src/check.cpp src/sweep.cpp src/gyro.cpp)
target_include_directories(gait_physics PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(gait_physics PUBLIC gait_robot gait_dynamics gait_simbus gait_table gait_common
                      PRIVATE gait_bullet gait_firmware_bioloid gait_host_warnings)
