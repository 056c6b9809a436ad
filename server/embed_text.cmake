# Writes OUT, a C++ source defining `std::string_view NAME()` with the text of IN.
# Usage: cmake -DIN=file -DOUT=file.cpp -DNAME=Function -DNAMESPACE=ns -P embed_text.cmake
file(READ "${IN}" text)
set(delim "hexapod_embed")
string(FIND "${text}" ")${delim}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )${delim}\"")
endif()
file(WRITE "${OUT}.tmp" "// Generated from ${IN} by embed_text.cmake; do not edit.\n#include <string_view>\nnamespace ${NAMESPACE} {\nstd::string_view ${NAME}() {\n  static constexpr std::string_view kText = R\"${delim}(${text})${delim}\";\n  return kText;\n}\n}  // namespace ${NAMESPACE}\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
