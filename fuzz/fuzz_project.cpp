// libFuzzer target: project files (projectFromJson takes the text; no file is needed). A project
// that parses must also survive being written and read again.
#include "FuzzInput.hpp"

#include "core/project/Project.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const std::string path = "/tmp/relievo-fuzz/project.relievo";
    relievo::Project project;
    try {
        project = relievo::projectFromJson(text, path);
    } catch (const relievo::Error&) {
        return 0;
    }
    const std::string written = relievo::projectToJson(project, path);
    try {
        relievo::projectFromJson(written, path);
    } catch (const relievo::Error& e) {
        std::fprintf(stderr, "fuzz: a parsed project does not read back: %s\n%s\n", e.what(), written.c_str());
        std::abort();
    }
    return 0;
}
