#include "gl.h"

namespace animz::gl {

#define ANIMZ_GL_DEFINE(type, name) type name = nullptr;
ANIMZ_GL_FUNCTIONS(ANIMZ_GL_DEFINE)
#undef ANIMZ_GL_DEFINE

const char* load(GetProc get_proc) {
  const char* missing = nullptr;
#define ANIMZ_GL_LOAD(type, name)                          \
  name = reinterpret_cast<type>(get_proc(#name));          \
  if (!name && !missing) missing = #name;
  ANIMZ_GL_FUNCTIONS(ANIMZ_GL_LOAD)
#undef ANIMZ_GL_LOAD
  return missing;
}

}  // namespace animz::gl
