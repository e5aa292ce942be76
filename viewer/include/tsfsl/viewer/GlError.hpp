// What goes wrong on the GL side: no display, no OpenGL 4.3 core, a shader that does not compile,
// a GL call that fails. One line a user can act on (e.g. "no display: set DISPLAY or run under
// xvfb-run -a"); tools map it to kExitBadInput (tools/common/ExitCodes.hpp): the environment, not
// the input, is at fault, yet nothing is written.
#pragma once

#include <stdexcept>

namespace tsfsl::viewer {

class GlError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

} // namespace tsfsl::viewer
