// How every tsfsl output is written: in full under a temporary name beside its target, then
// renamed over it, so that a reader never sees half a file and a write that fails or is killed
// leaves the previous output as it was. This is the one rule of the temporary's name, and of
// removing what a killed run left behind.
#pragma once

#include <filesystem>

namespace tsfsl::format {

// A fresh temporary for `target`, beside it (a rename cannot cross file systems):
// `.NAME.tsfsl-tmp.HOST.PID.N` followed by the target's extension (OpenMesh picks its writer by
// it). N counts the temporaries of this process. First removes the temporaries of `target` that
// processes of this host left and that are gone (`kill -9`), files or directories, so a killed
// write leaves its temporary only until the same target is written again.
[[nodiscard]] std::filesystem::path outputTemporary(const std::filesystem::path& target);

} // namespace tsfsl::format
