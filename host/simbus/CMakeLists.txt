# Simulated Dynamixel Protocol 1.0 bus of AX-12A servos: the in-process library the tests link, and
# gait-simbus, the same bus served on a pseudo-terminal for the POSIX firmware and the Python tools.
add_library(gait_simbus STATIC
  src/ax12.cpp
  src/bus.cpp
  src/pty.cpp
  src/pty_server.cpp)
target_include_directories(gait_simbus PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
# The packet codec is the project's shared C one (gait/dxl.h); the simulator must not grow its own.
target_link_libraries(gait_simbus PUBLIC gait_shared gait_common)
target_compile_features(gait_simbus PUBLIC cxx_std_17)

add_executable(gait-simbus simbus_main.cpp)
target_link_libraries(gait-simbus PRIVATE gait_simbus)

# The host's shared warning set (host/common) when it is there; the same flags otherwise, so that a
# stand-alone build of shared/ + simbus/ is held to the same standard.
if(NOT TARGET gait_host_warnings)
  add_library(gait_host_warnings INTERFACE)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(gait_host_warnings INTERFACE -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion)
  endif()
endif()
target_link_libraries(gait_simbus PRIVATE gait_host_warnings)
target_link_libraries(gait-simbus PRIVATE gait_host_warnings)
