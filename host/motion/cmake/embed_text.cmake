# Writes a C++ source that defines gait::motion::builtin_walk_text() as the bytes of a text file, so the
# built-in walk is part of the gaitc binary. Run as: cmake -DINPUT=<file> -DOUTPUT=<file.cpp> -P embed_text.cmake
# The bytes go in as a hex array, not a raw string literal, so no content can end the literal early.
if(NOT DEFINED INPUT OR NOT DEFINED OUTPUT)
  message(FATAL_ERROR "embed_text.cmake needs -DINPUT=<text file> -DOUTPUT=<C++ source>")
endif()
file(READ "${INPUT}" hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
get_filename_component(input_name "${INPUT}" NAME)
file(WRITE "${OUTPUT}.tmp"
  "// Generated at build time by host/motion/cmake/embed_text.cmake from ${input_name}; do not edit.\n"
  "#include \"gait/motion/builtin_walk.hpp\"\n\n"
  "namespace gait::motion {\n"
  "namespace {\n"
  "// The file's bytes and a terminating NUL, which the view leaves out.\n"
  "constexpr char kBuiltinWalkText[] = {${bytes}0x00};\n"
  "}  // namespace\n\n"
  "std::string_view builtin_walk_text() { return std::string_view(kBuiltinWalkText, sizeof kBuiltinWalkText - 1); }\n\n"
  "}  // namespace gait::motion\n")
# Replace the output only when it changes, so an unchanged walk does not rebuild gaitc.
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
