# The C code compiled into both the host and the firmware: gait table format and interpolator,
# Dynamixel Protocol 1.0 codec, CRC-32. Plain C99 with fixed-width integers, no heap, no floating point.
add_library(gait_shared STATIC src/crc32.c src/table.c src/dxl.c)
target_include_directories(gait_shared PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
set_target_properties(gait_shared PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(gait_shared PRIVATE -Wall -Wextra -Wconversion -Wshadow -Werror=implicit-function-declaration)
endif()
