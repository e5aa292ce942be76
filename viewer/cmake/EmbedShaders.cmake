# cmake -DOUTPUT=FILE.cpp "-DSHADERS=NAME=FILE|NAME=FILE|..." -P EmbedShaders.cmake
# Writes FILE.cpp defining, for each NAME=FILE, tsfsl::viewer::shaders::NAME (declared in
# viewer/include/tsfsl/viewer/Shaders.hpp) as a ShaderSource: the file's name and its text as a
# C++ raw string literal. The literal's delimiter is chosen so that its closing sequence
# )DELIM" does not occur in the text (a raw string ends at the first one).
cmake_minimum_required(VERSION 3.25)

set(cpp "// Generated at build time by viewer/cmake/EmbedShaders.cmake: do not edit.\n")
string(APPEND cpp "#include \"tsfsl/viewer/Shaders.hpp\"\n\nnamespace tsfsl::viewer::shaders {\n")
string(REPLACE "|" ";" shaders "${SHADERS}")
foreach(shader IN LISTS shaders)
  string(REGEX MATCH "^([^=]+)=(.+)$" matched "${shader}")
  if(NOT matched)
    message(FATAL_ERROR "EmbedShaders: '${shader}' is not NAME=FILE")
  endif()
  set(name "${CMAKE_MATCH_1}")
  set(file "${CMAKE_MATCH_2}")
  file(READ "${file}" text)
  set(delimiter "glsl")
  set(n 0)
  string(FIND "${text}" ")${delimiter}\"" found)
  while(NOT found EQUAL -1)
    math(EXPR n "${n} + 1")
    set(delimiter "glsl${n}")
    string(FIND "${text}" ")${delimiter}\"" found)
  endwhile()
  get_filename_component(base "${file}" NAME)
  string(APPEND cpp "\nconst ShaderSource ${name}{\"${base}\", R\"${delimiter}(${text})${delimiter}\"};\n")
endforeach()
string(APPEND cpp "\n} // namespace tsfsl::viewer::shaders\n")

# rewritten only when changed, so that an unchanged shader does not recompile the library
set(old "")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL cpp)
  file(WRITE "${OUTPUT}" "${cpp}")
endif()
