# gait_common: what several host stages share — the input-error type, whole-file reads and the atomic
# write (temporary file + rename), and strict text/number parsing for the .mot, CSV and option readers.

# The warning set of every host stage library, test and tool; linked PRIVATE so it never leaks to users.
add_library(gait_host_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(gait_host_warnings INTERFACE -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion)
endif()

add_library(gait_common STATIC src/error.cpp src/file_io.cpp src/text.cpp)
target_include_directories(gait_common PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_compile_features(gait_common PUBLIC cxx_std_17)
target_link_libraries(gait_common PRIVATE gait_host_warnings)
