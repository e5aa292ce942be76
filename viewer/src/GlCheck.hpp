// glGetError after a GL call that may fail (buffer storage, dispatch): a GlError naming the call,
// instead of garbage read back later.
#pragma once

#include "tsfsl/viewer/GlError.hpp"

#include <epoxy/gl.h>
#include <string>

namespace tsfsl::viewer {

inline void checkGl(const char* what) {
    const GLenum error = glGetError();
    if (error != GL_NO_ERROR)
        throw GlError(std::string(what) + " failed: GL error " +
                      std::to_string(static_cast<unsigned>(error)));
}

} // namespace tsfsl::viewer
