# Writes OUT, a C++ file defining gnssray::detail::kViewerHtml with the text of IN.
file(READ ${IN} content)
string(FIND "${content}" ")GNSSRAYTEXT\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter")
endif()
file(WRITE ${OUT} "// Generated from ${IN}; do not edit.\n#include <string_view>\nnamespace gnssray::detail {\nextern const std::string_view kViewerHtml;\nconst std::string_view kViewerHtml = R\"GNSSRAYTEXT(${content})GNSSRAYTEXT\";\n}\n")
