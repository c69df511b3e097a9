#include "core/image/AtomicFile.hpp"

#include "core/Error.hpp"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace relievo {
namespace fs = std::filesystem;

void writeFileAtomically(const std::string& path, const std::string& contents) {
    const fs::path p(path);
    const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error("'" + path + "': cannot write, folder '" + dir.string() + "' does not exist");
    static std::atomic<int> counter{0};
    std::string name(1, '.');  // piecewise: GCC 12 warns falsely on `"." + string`
    name.append(p.filename().string()).append(".tmp-").append(std::to_string(::getpid()));
    name.append("-").append(std::to_string(counter++));
    const fs::path tmp = dir / name;
    {
        std::ofstream f(tmp, std::ios::binary);
        f << contents;
        f.close();
        if (!f) {
            fs::remove(tmp, ec);
            throw Error("'" + path + "': writing failed");
        }
    }
    fs::rename(tmp, p, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error("'" + path + "': could not move the finished file into place (" + ec.message() + ")");
    }
}

}  // namespace relievo
