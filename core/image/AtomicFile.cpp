#include "core/image/AtomicFile.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"
#include "core/io/OutputSet.hpp"

#include <filesystem>
#include <fstream>

namespace relievo {
namespace fs = std::filesystem;

void writeFileAtomically(const std::string& path, const std::string& contents) {
    const fs::path p(path);
    const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw Error(quotedPath(path) + ": cannot write, folder " + quotedPath(dir.string()) + " does not exist");
    const fs::path tmp(temporaryPathFor(path));  // short: a long target name still fits NAME_MAX
    {
        std::ofstream f(tmp, std::ios::binary);
        f << contents;
        f.close();
        if (!f) {
            fs::remove(tmp, ec);
            throw Error(quotedPath(path) + ": writing failed");
        }
    }
    fs::rename(tmp, p, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error(quotedPath(path) + ": could not move the finished file into place (" + ec.message() + ")");
    }
}

}  // namespace relievo
