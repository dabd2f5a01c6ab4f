# Turns a text file into a C++ raw string constant named VAR (the embedded default material, the export schema).
file(READ "${INPUT}" content)
set(delim "RELIEF_EMBED")
if(NOT VAR)
  set(VAR kEmbeddedDefaultMaterial)
endif()
file(WRITE "${OUTPUT}.tmp" "// Generated from ${INPUT}; do not edit.\n#pragma once\nnamespace relief {\ninline constexpr const char* ${VAR} = R\"${delim}(${content})${delim}\";\n}\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
