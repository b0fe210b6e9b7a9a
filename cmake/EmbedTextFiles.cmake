# Writes OUTPUT, a C++ source defining
#   const std::vector<std::pair<std::string_view, std::string_view>>& NAME()
# in namespace NAMESPACE, pairing each input file's stem with its text.
# Called as a script: cmake -DOUTPUT=... -DNAME=... -DNAMESPACE=... -DFILES="a;b" -P this
set(body "")
foreach(file ${FILES})
  get_filename_component(stem ${file} NAME_WE)
  file(READ ${file} text)
  string(APPEND body "      {\"${stem}\", R\"ipp_embed(${text})ipp_embed\"},\n")
endforeach()
file(WRITE ${OUTPUT}.tmp
"// Generated from ${FILES}; do not edit.
#include <string_view>
#include <utility>
#include <vector>

namespace ${NAMESPACE} {

const std::vector<std::pair<std::string_view, std::string_view>>& ${NAME}() {
  static const std::vector<std::pair<std::string_view, std::string_view>> files = {
${body}  };
  return files;
}

}  // namespace ${NAMESPACE}
")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
