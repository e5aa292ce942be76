// The exit codes every tsfsl tool returns: one convention, so that scripts can tell a mesh with
// findings from bad input from a disk that is full. README "Exit codes" says the same for users.
#pragma once

namespace tsfsl::tools {

enum ExitCode : int {
    kExitOk = 0,           // done: the report or output was written
    kExitMeshFindings = 1, // tsfsl-stats: the mesh failed checks (the report is still written)
    kExitBadInput = 2,     // bad input file or bad options: nothing was written
    kExitWriteFailed = 3,  // the output could not be written (nothing is left behind)
    kExitRaysLost = 4,     // tsfsl-render: rays were lost in the walk (the image is written)
};

} // namespace tsfsl::tools
