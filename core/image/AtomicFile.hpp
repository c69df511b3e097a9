#pragma once
// Text files written atomically: a temporary file beside the target, then a rename, so a crash
// or a full disk never leaves half a file under the real name.
#include <string>

namespace relievo {

// Throws Error naming `path` when its folder is missing or writing fails (no temporary is left).
void writeFileAtomically(const std::string& path, const std::string& contents);

}  // namespace relievo
