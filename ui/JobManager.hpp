#pragma once
// Background jobs: a core algorithm runs on a pool thread (QtConcurrent + QPromise), reports
// progress and polls cancellation through relievo::Progress, and its result lands on the GUI
// thread only when complete. A cancelled or failed job changes nothing. Jobs run at a lower
// priority than the GUI thread and the renderer (the pool thread and every TBB worker that
// helps it), so that a cone map computing on every core does not starve the view.
#include "core/Progress.hpp"

#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QObject>
#include <QPromise>
#include <QString>
#include <QtConcurrent>

#include <functional>
#include <map>
#include <memory>

namespace relievo::ui {

class JobManager : public QObject {
    Q_OBJECT
public:
    explicit JobManager(QObject* parent = nullptr) : QObject(parent) {}
    ~JobManager() override;

    struct JobState {
        QString name;
        double progress = 0.0;
        QElapsedTimer elapsed;
        std::function<void()> cancel;
    };

    // Starts `work` on the pool. On success `onDone` runs on the GUI thread with the result;
    // on failure `onError` gets the message; a cancelled job calls `onCancelled`. Exactly one of
    // them runs, before jobFinished. Returns the job's id.
    template <class T>
    int start(const QString& name, std::function<T(Progress&)> work, std::function<void(T)> onDone,
              std::function<void(QString)> onError = {}, std::function<void()> onCancelled = {});

    void cancel(int id);
    void cancelAll();
    const std::map<int, JobState>& jobs() const { return jobs_; }
    bool busy() const { return !jobs_.empty(); }
    // Blocks until every job has finished (for shutdown).
    void waitForAll();

    // Runs `f` on this thread at the background priority (nice 10 on Linux, for this thread
    // and for the TBB workers of the parallel loops `f` runs). A thread once lowered stays so:
    // pool and TBB threads do only background work in the studio.
    static void runAtBackgroundPriority(const std::function<void()>& f);
    // The nice value the jobs' threads run at (Linux; elsewhere QThread::LowPriority is asked).
    static constexpr int backgroundNice = 10;

signals:
    void jobStarted(int id, const QString& name);
    void jobProgress(int id, double fraction);
    void jobFinished(int id, const QString& name, bool succeeded, const QString& message);

private:
    template <class T> class PromiseProgress;
    std::map<int, JobState> jobs_;
    int nextId_ = 1;
};

template <class T> class JobManager::PromiseProgress : public Progress {
public:
    explicit PromiseProgress(QPromise<T>& p) : promise_(p) {}
    void report(double fraction) override {
        const int v = int(std::clamp(fraction, 0.0, 1.0) * 1000.0);
        if (v > last_) {  // monotonic by construction
            last_ = v;
            promise_.setProgressValue(v);
        }
    }
    bool cancelled() const override { return promise_.isCanceled(); }

private:
    QPromise<T>& promise_;
    int last_ = -1;
};

template <class T>
int JobManager::start(const QString& name, std::function<T(Progress&)> work, std::function<void(T)> onDone,
                      std::function<void(QString)> onError, std::function<void()> onCancelled) {
    const int id = nextId_++;
    auto error = std::make_shared<QString>();
    auto* watcher = new QFutureWatcher<T>(this);
    QFuture<T> future = QtConcurrent::run([work, error](QPromise<T>& promise) {
        promise.setProgressRange(0, 1000);
        PromiseProgress<T> progress(promise);
        if (promise.isCanceled()) return;  // cancelled while it waited for a thread
        runAtBackgroundPriority([&] {
            try {
                T result = work(progress);
                if (!promise.isCanceled()) promise.addResult(std::move(result));
            } catch (const Cancelled&) {
            } catch (const std::bad_alloc&) {
                *error = tr("out of memory");
            } catch (const std::exception& e) {
                *error = QString::fromStdString(e.what());
            }
        });
    });
    JobState state;
    state.name = name;
    state.elapsed.start();
    state.cancel = [future]() mutable { future.cancel(); };
    jobs_[id] = std::move(state);
    connect(watcher, &QFutureWatcher<T>::progressValueChanged, this, [this, id](int v) {
        auto it = jobs_.find(id);
        if (it == jobs_.end()) return;
        it->second.progress = v / 1000.0;
        emit jobProgress(id, it->second.progress);
    });
    connect(watcher, &QFutureWatcher<T>::finished, this, [this, id, watcher, error, onDone, onError, onCancelled]() {
        const QString jobName = jobs_.count(id) ? jobs_[id].name : QString();
        jobs_.erase(id);
        QFuture<T> f = watcher->future();
        watcher->deleteLater();
        if (f.isCanceled() || (f.resultCount() == 0 && error->isEmpty())) {
            if (onCancelled) onCancelled();
            emit jobFinished(id, jobName, false, tr("cancelled"));
        } else if (!error->isEmpty()) {
            if (onError) onError(*error);
            emit jobFinished(id, jobName, false, *error);
        } else {
            if (onDone) onDone(f.takeResult());
            emit jobFinished(id, jobName, true, QString());
        }
    });
    watcher->setFuture(future);
    emit jobStarted(id, name);
    return id;
}

}  // namespace relievo::ui
