#pragma once
// All-or-nothing outputs (docs/LIMITS.md): every file of one run is written to a short
// temporary name in its target's folder, and only when all of them are complete are they
// renamed onto their targets. A failure anywhere (a writer throws, the disk fills, memory runs
// out, a rename fails) leaves every file that existed before exactly as it was, and no
// temporary behind. Temporary names are ".rlv-<pid>-<n>.tmp<ext>", so a target name of any
// length allowed by the file system works, and the extension still picks the writer's format.
#include <functional>
#include <string>
#include <vector>

namespace relievo {

// A short temporary name in `target`'s folder with `target`'s extension (used by OutputSet,
// writeImage and writeFileAtomically).
std::string temporaryPathFor(const std::string& target);

class OutputSet {
public:
    using Writer = std::function<void(const std::string& temporaryPath)>;

    OutputSet() = default;
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;
    ~OutputSet();  // removes every temporary not committed

    // Checks now that `target` can be written (its folder exists, it is not a folder, it is
    // not already in this set), so a bad name fails before any work. Throws Error naming it.
    void add(const std::string& target);
    // Writes one added target's content to its temporary now (the writer gets the temporary's
    // path). An Error from the writer is rethrown naming the target, not the temporary.
    void write(const std::string& target, const Writer& writer);
    // add + write.
    void addAndWrite(const std::string& target, const Writer& writer) { add(target), write(target, writer); }
    // Renames every temporary onto its target once all added targets are written. If a rename
    // fails, the targets already replaced get their previous files back.
    void commit();

    const std::vector<std::string>& targets() const;

private:
    struct Entry {
        std::string target, temporary, backup;
        bool written = false, existed = false, renamed = false;
    };
    Entry& find(const std::string& target);
    std::vector<Entry> entries_;
    mutable std::vector<std::string> names_;
    bool committed_ = false;
};

}  // namespace relievo
