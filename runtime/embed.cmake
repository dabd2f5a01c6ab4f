# Turns a text file into a C++ raw string constant (the embedded default material).
file(READ "${INPUT}" content)
set(delim "RELIEF_EMBED")
file(WRITE "${OUTPUT}.tmp" "// Generated from ${INPUT}; do not edit.\n#pragma once\nnamespace relief {\ninline constexpr const char* kEmbeddedDefaultMaterial = R\"${delim}(${content})${delim}\";\n}\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
