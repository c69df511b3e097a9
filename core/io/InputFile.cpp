#include "core/io/InputFile.hpp"

#include "core/Error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace relievo {

std::string quotedPath(std::string_view path) {
    std::string out;
    out.reserve(path.size() + 2);
    out += '\'';
    for (const char ch : path) {
        const auto c = static_cast<unsigned char>(ch);
        switch (c) {
        case 0: out += "\\0"; break;
        case '\n': out += "\\n"; break;
        case '\r': out += "\\r"; break;
        case '\t': out += "\\t"; break;
        case '\\': out += "\\\\"; break;
        default:
            if (c < 0x20 || c == 0x7f) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\x%02x", unsigned(c));
                out += buf;
            } else {
                out += ch;
            }
        }
    }
    out += '\'';
    return out;
}

std::string byteSizeText(std::uint64_t bytes) {
    static const char* units[] = {"KiB", "MiB", "GiB", "TiB"};
    if (bytes < 1024) return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
    double v = double(bytes);
    int u = -1;
    while (v >= 1024.0 && u < 3) v /= 1024.0, ++u;
    char buf[32];
    std::snprintf(buf, sizeof buf, v < 10.0 ? "%.1f %s" : "%.0f %s", v, units[u]);
    return buf;
}

namespace {

Error fail(const std::string& path, const std::string& problem) { return Error(quotedPath(path) + ": " + problem); }

// "a folder", "a named pipe", ... for what is not a regular file.
const char* kindOf(const struct stat& st) {
    if (S_ISDIR(st.st_mode)) return "a folder";
    if (S_ISFIFO(st.st_mode)) return "a named pipe";
    if (S_ISSOCK(st.st_mode)) return "a socket";
    if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "a device";
    return "a special file";
}

std::string withArticle(std::string_view noun) {
    const bool vowel = !noun.empty() && std::strchr("aeiouAEIOU", noun.front()) != nullptr;
    return std::string(vowel ? "an " : "a ") + std::string(noun);
}

void checkStat(const std::string& path, const struct stat& st, std::uint64_t maxBytes, std::string_view what) {
    if (!S_ISREG(st.st_mode)) throw fail(path, std::string("is ") + kindOf(st) + ", not " + withArticle(what) + " file");
    const auto size = std::uint64_t(st.st_size);
    if (size == 0) throw fail(path, "file is empty");
    if (size > maxBytes)
        throw fail(path, "file is " + byteSizeText(size) + ", more than " + withArticle(what) + " file can plausibly be (at most " +
                             byteSizeText(maxBytes) + ")");
}

void checkName(const std::string& path) {
    if (path.empty()) throw Error("no file name given (the path is empty)");
    if (path.find('\0') != std::string::npos) throw fail(path, "a file name cannot contain a NUL character");
}

// Opens without blocking (O_NONBLOCK: a pipe with no writer does not wait) and without
// becoming the controlling terminal; -1 with errno on failure.
int openNonBlocking(const std::string& path) { return ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC); }

std::string openProblem(int err) {
    if (err == ENOENT || err == ENOTDIR) return "file not found";
    if (err == EACCES || err == EPERM) return "cannot be read (permission denied)";
    return std::string("cannot be opened (") + std::strerror(err) + ")";
}

}  // namespace

std::uint64_t checkInputFile(const std::string& path, std::uint64_t maxBytes, std::string_view what) {
    checkName(path);
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw fail(path, openProblem(errno));
    checkStat(path, st, maxBytes, what);  // before any open: a pipe is refused here
    const int fd = openNonBlocking(path);
    if (fd < 0) throw fail(path, openProblem(errno));
    struct stat opened {};
    const bool ok = ::fstat(fd, &opened) == 0;
    ::close(fd);
    if (!ok) throw fail(path, "cannot be read");
    checkStat(path, opened, maxBytes, what);
    return std::uint64_t(opened.st_size);
}

std::string readInputFile(const std::string& path, std::uint64_t maxBytes, std::string_view what) {
    checkInputFile(path, maxBytes, what);
    const int fd = openNonBlocking(path);
    if (fd < 0) throw fail(path, openProblem(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        ::close(fd);
        throw fail(path, "cannot be read");
    }
    try {
        checkStat(path, st, maxBytes, what);  // the descriptor's own file, whatever the name now names
    } catch (...) {
        ::close(fd);
        throw;
    }
    // A regular file: blocking reads are fine and simpler from here on.
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    std::string data;
    data.resize(std::size_t(st.st_size));
    std::size_t done = 0;
    while (done < data.size()) {
        const ssize_t n = ::read(fd, data.data() + done, data.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            const int err = errno;
            ::close(fd);
            throw fail(path, std::string("reading failed (") + std::strerror(err) + ")");
        }
        if (n == 0) break;  // shrank while being read: what is there is parsed (and refused if cut)
        done += std::size_t(n);
    }
    ::close(fd);
    data.resize(done);
    return data;
}

}  // namespace relievo
