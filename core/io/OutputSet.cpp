#include "core/io/OutputSet.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"

#include <atomic>
#include <filesystem>
#include <unistd.h>

namespace relievo {
namespace fs = std::filesystem;

namespace {

fs::path folderOf(const std::string& target) {
    const fs::path dir = fs::path(target).parent_path();
    return dir.empty() ? fs::path(".") : dir;
}

std::string replaceAll(std::string text, const std::string& from, const std::string& to) {
    if (from.empty()) return text;
    for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
        text.replace(at, from.size(), to);
    return text;
}

void removeQuietly(const std::string& path) {
    if (path.empty()) return;
    std::error_code ec;
    fs::remove(path, ec);
}

}  // namespace

std::string temporaryPathFor(const std::string& target) {
    static std::atomic<unsigned> counter{0};
    std::string name = ".rlv-";
    name.append(std::to_string(::getpid())).append("-").append(std::to_string(counter++)).append(".tmp");
    name.append(fs::path(target).extension().string());
    const fs::path dir = fs::path(target).parent_path();
    return (dir.empty() ? fs::path(name) : dir / name).string();
}

OutputSet::~OutputSet() {
    if (committed_) return;
    for (const Entry& e : entries_) {
        removeQuietly(e.temporary);
        removeQuietly(e.backup);
    }
}

void OutputSet::add(const std::string& target) {
    if (target.empty()) throw Error("output path is empty");
    if (target.find('\0') != std::string::npos) throw Error(quotedPath(target) + ": a file name cannot contain a NUL character");
    std::error_code ec;
    const fs::path dir = folderOf(target);
    if (!fs::is_directory(dir, ec))
        throw Error(quotedPath(target) + ": cannot write, folder " + quotedPath(dir.string()) + " does not exist");
    if (fs::is_directory(target, ec)) throw Error(quotedPath(target) + ": cannot write, it is a folder");
    for (const Entry& e : entries_)
        if (fs::path(e.target).lexically_normal() == fs::path(target).lexically_normal())
            throw Error(quotedPath(target) + ": named as two outputs of one command");
    entries_.push_back({target, temporaryPathFor(target), {}, false, false, false});
}

OutputSet::Entry& OutputSet::find(const std::string& target) {
    for (Entry& e : entries_)
        if (e.target == target) return e;
    throw Error(quotedPath(target) + ": written before it was added to the outputs");  // a programming error
}

void OutputSet::write(const std::string& target, const Writer& writer) {
    Entry& e = find(target);
    removeQuietly(e.temporary);
    try {
        writer(e.temporary);
    } catch (const Error& err) {
        removeQuietly(e.temporary);
        // The writer names the file it was given; the person named the target.
        std::string msg = replaceAll(err.what(), quotedPath(e.temporary), quotedPath(e.target));
        msg = replaceAll(msg, e.temporary, e.target);
        throw Error(msg);
    } catch (...) {
        removeQuietly(e.temporary);
        throw;
    }
    std::error_code ec;
    if (!fs::is_regular_file(e.temporary, ec)) throw Error(quotedPath(target) + ": writing failed (no file was produced)");
    e.written = true;
}

void OutputSet::commit() {
    for (const Entry& e : entries_)
        if (!e.written) throw Error(quotedPath(e.target) + ": not written (the command stopped before this output)");
    // Keep each previous file under a second name (a hard link: the target itself never goes
    // missing) until every rename has succeeded.
    for (Entry& e : entries_) {
        std::error_code ec;
        e.existed = fs::exists(fs::symlink_status(e.target, ec));
        if (!e.existed) continue;
        e.backup = temporaryPathFor(e.target);
        fs::create_hard_link(e.target, e.backup, ec);
        if (ec) e.backup.clear();  // no hard links here: the renames below are still each atomic
    }
    for (Entry& e : entries_) {
        std::error_code ec;
        fs::rename(e.temporary, e.target, ec);
        if (!ec) {
            e.renamed = true;
            continue;
        }
        // Undo: previous files back, new files that had no predecessor removed.
        for (Entry& done : entries_) {
            if (!done.renamed) continue;
            std::error_code undo;
            if (done.existed && !done.backup.empty()) fs::rename(done.backup, done.target, undo), done.backup.clear();
            else if (!done.existed) fs::remove(done.target, undo);
        }
        throw Error(quotedPath(e.target) + ": could not move the finished file into place (" + ec.message() + ")");
    }
    committed_ = true;
    for (Entry& e : entries_) removeQuietly(e.backup);
}

const std::vector<std::string>& OutputSet::targets() const {
    names_.clear();
    for (const Entry& e : entries_) names_.push_back(e.target);
    return names_;
}

}  // namespace relievo
