// Writing the files training produces (model, optimizer, checkpoint), without libtorch.
#pragma once

#include <filesystem>
#include <string>

namespace quadplan::learning {

// Writes `bytes` to `temp` (open, write, fsync, close), then renames it to `path`. On failure
// removes `temp` if it created it and throws std::runtime_error("PATH: cannot write: REASON")
// with the errno reason. `temp` must be on the same file system as `path`.
void write_file_checked(const std::filesystem::path& path, const std::string& bytes,
                        const std::filesystem::path& temp);

}  // namespace quadplan::learning
