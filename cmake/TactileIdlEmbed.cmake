# Writes a C++ file holding the IDL texts (cmake -P), read by tactile::idl::embedded_files().
set(body "")
foreach(f ${FILES})
  file(READ ${ROOT}/${f} text)
  string(APPEND body "    {\"${f}\", R\"tactile_idl(${text})tactile_idl\"},\n")
endforeach()
file(WRITE ${OUT}.new "// Generated from idl/ by TactileIdlEmbed.cmake; do not edit.\n#include \"tactile/idl/embedded.hpp\"\n\nnamespace tactile::idl {\nconst std::vector<EmbeddedFile>& embedded_files() {\n  static const std::vector<EmbeddedFile> files = {\n${body}  };\n  return files;\n}\n}  // namespace tactile::idl\n")
file(COPY_FILE ${OUT}.new ${OUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUT}.new)
