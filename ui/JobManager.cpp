// TBB before any Qt header: Qt's `emit` macro would rewrite TBB's emit() members.
#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>

#include "ui/JobManager.hpp"

#include <QThread>
#include <QThreadPool>

#ifdef __linux__
#include <sys/resource.h>
#include <unistd.h>
#endif

namespace relievo::ui {

namespace {

// Lowers the calling thread, once. On Linux nice is per thread; QThread::setPriority maps its
// levels onto SCHED_OTHER's single static priority there, which changes nothing.
void lowerThisThread() {
    thread_local bool lowered = false;
    if (lowered) return;
    lowered = true;
#ifdef __linux__
    const id_t tid = id_t(::gettid());
    if (getpriority(PRIO_PROCESS, tid) < JobManager::backgroundNice) setpriority(PRIO_PROCESS, tid, JobManager::backgroundNice);
#else
    if (QThread* t = QThread::currentThread()) t->setPriority(QThread::LowPriority);
#endif
}

// Every thread that enters the job's arena (the TBB workers of core's parallel loops) runs at
// the background priority too.
class LowerEntrants : public tbb::task_scheduler_observer {
public:
    explicit LowerEntrants(tbb::task_arena& arena) : tbb::task_scheduler_observer(arena) { observe(true); }
    ~LowerEntrants() override { observe(false); }
    void on_scheduler_entry(bool) override { lowerThisThread(); }
};

}  // namespace

void JobManager::runAtBackgroundPriority(const std::function<void()>& f) {
    lowerThisThread();
    tbb::task_arena arena;  // all cores, as the implicit arena would have
    LowerEntrants observer(arena);
    arena.execute(f);
}

JobManager::~JobManager() {
    cancelAll();
    waitForAll();
}

void JobManager::cancel(int id) {
    auto it = jobs_.find(id);
    if (it != jobs_.end() && it->second.cancel) it->second.cancel();
}

void JobManager::cancelAll() {
    for (auto& [id, job] : jobs_)
        if (job.cancel) job.cancel();
}

void JobManager::waitForAll() { QThreadPool::globalInstance()->waitForDone(); }

}  // namespace relievo::ui
