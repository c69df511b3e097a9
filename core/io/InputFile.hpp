#pragma once
// The gate every loader goes through before it opens a file: the path must name a regular,
// readable file of a plausible size. Pipes, folders and devices are refused from stat alone,
// so a named pipe never blocks a reader. Every message names the file ("'<path>': <problem>")
// with quotedPath, which shows control characters and NUL escaped, so a message never stops
// at a NUL or breaks a line.
#include <cstdint>
#include <string>
#include <string_view>

namespace relievo {

// '<path>' for messages: the whole path, with NUL as \0, other control characters as \n, \t
// or \xNN, and a backslash as \\ (so an escape in the text is never taken for a character).
std::string quotedPath(std::string_view path);

// Plausible sizes per kind of input file (docs/LIMITS.md).
inline constexpr std::uint64_t maxLightSetJsonBytes = 16ull << 20;  // 16384 lights need about 2.5 MB
inline constexpr std::uint64_t maxProjectBytes = 4ull << 20;        // a project is a page of settings and paths

// Checks `path` without blocking: not empty, no NUL, exists, is a regular file (not a folder,
// named pipe, socket or device), can be opened for reading, and holds 1 to maxBytes bytes.
// `what` names the expected kind in messages ("light set", "image", ...). Returns the size.
// Throws Error "'<path>': <problem>".
std::uint64_t checkInputFile(const std::string& path, std::uint64_t maxBytes, std::string_view what = "file");

// checkInputFile, then the whole file's bytes (for text formats: JSON light sets, projects).
// The file is opened without blocking and checked again on the open descriptor, so a file
// replaced by a pipe between the check and the open is refused too.
std::string readInputFile(const std::string& path, std::uint64_t maxBytes, std::string_view what = "file");

// "1.5 GiB", "512 KiB", "17 bytes": sizes in messages.
std::string byteSizeText(std::uint64_t bytes);

}  // namespace relievo
