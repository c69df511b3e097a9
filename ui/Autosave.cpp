#include "ui/Autosave.hpp"

#include "core/Error.hpp"
#include "core/image/AtomicFile.hpp"
#include "ui/Document.hpp"

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QLockFile>
#include <QStandardPaths>

#include <algorithm>
#include <atomic>

namespace relievo::ui {

namespace {
const char* const copySuffix = ".relievo";
const char* const lockSuffix = ".lock";
const char* const documentSuffix = ".document";

// The lock's age says nothing: a session may run for days. Only a dead owner makes it stale.
std::unique_ptr<QLockFile> lockFile(const QString& path) {
    auto lock = std::make_unique<QLockFile>(path);
    lock->setStaleLockTime(0);
    return lock;
}
}  // namespace

QString Autosave::defaultDirectory() {
    const QString env = qEnvironmentVariable("RELIEVO_RECOVERY_DIR");
    if (!env.isEmpty()) return QDir(env).absolutePath();
    return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + QStringLiteral("/recovery");
}

Autosave::Autosave(Document* doc, const QString& directory, QObject* parent)
    : QObject(parent), doc_(doc), dir_(QDir(directory).absolutePath()) {
    // The pid alone could meet a dead session's files of the same pid; the time makes it unique
    // across processes, the count within one.
    static std::atomic<int> made{0};
    session_ = QStringLiteral("%1-%2-%3").arg(QCoreApplication::applicationPid()).arg(QDateTime::currentMSecsSinceEpoch()).arg(made++);
    connect(doc_, &Document::changed, this, [this] { changed_ = true; });
    connect(doc_, &Document::modifiedChanged, this, [this](bool modified) {
        changed_ = true;
        // Saved, or undone back to the saved state: nothing left to recover.
        if (!modified && running()) removeOwnCopy();
    });
    connect(&timer_, &QTimer::timeout, this, [this] { saveNow(); });
}

Autosave::~Autosave() { stop(); }

QString Autosave::path(const QString& session, const char* suffix) const {
    return dir_ + QLatin1Char('/') + session + QLatin1String(suffix);
}

QString Autosave::recoveryFile() const { return path(session_, copySuffix); }

bool Autosave::start(int intervalMs) {
    if (running()) return true;
    error_.clear();
    if (!QDir().mkpath(dir_)) {
        error_ = tr("Autosave is off: the recovery folder '%1' cannot be created").arg(dir_);
        return false;
    }
    auto lock = lockFile(path(session_, lockSuffix));
    if (!lock->tryLock(0)) {
        error_ = tr("Autosave is off: '%1' cannot be locked").arg(path(session_, lockSuffix));
        return false;
    }
    lock_ = std::move(lock);
    changed_ = doc_->isModified();
    timer_.start(std::max(1, intervalMs));
    return true;
}

void Autosave::stop() {
    timer_.stop();
    if (!lock_) return;
    removeOwnCopy();
    lock_.reset();  // unlocks: removes the lock file
}

void Autosave::removeOwnCopy() {
    QFile::remove(recoveryFile());
    QFile::remove(path(session_, documentSuffix));
}

bool Autosave::saveNow() {
    if (!running()) return false;
    if (!doc_->isModified()) {
        removeOwnCopy();
        return true;
    }
    if (!changed_ && QFileInfo::exists(recoveryFile())) return true;
    try {
        // The document's path first: a crash between the two writes leaves a copy that still
        // names its document (the path changes only by saving, which removes the copy anyway).
        writeFileAtomically(path(session_, documentSuffix).toStdString(), doc_->filePath().toStdString());
        saveProjectFile(doc_->project(), recoveryFile().toStdString());
    } catch (const std::exception& e) {
        emit failed(tr("Autosave failed: %1").arg(QString::fromStdString(e.what())));
        return false;
    }
    changed_ = false;
    emit written(recoveryFile());
    return true;
}

std::vector<Autosave::Recovery> Autosave::claimOrphans() {
    std::vector<Recovery> found;
    const QFileInfoList copies = QDir(dir_).entryInfoList({QStringLiteral("*") + QLatin1String(copySuffix)}, QDir::Files);
    for (const QFileInfo& copy : copies) {
        const QString session = copy.completeBaseName();
        if (session == session_) continue;
        const bool alreadyClaimed =
            std::any_of(claims_.begin(), claims_.end(), [&](const auto& c) { return c.first == session; });
        if (!alreadyClaimed) {
            auto lock = lockFile(path(session, lockSuffix));
            if (!lock->tryLock(0)) continue;  // its session still runs (or another studio claimed it)
            claims_.emplace_back(session, std::move(lock));
        }
        Recovery r;
        r.session = session;
        r.file = copy.absoluteFilePath();
        r.savedAt = copy.lastModified();
        QFile doc(path(session, documentSuffix));
        if (doc.open(QIODevice::ReadOnly)) r.documentPath = QString::fromUtf8(doc.readAll());
        found.push_back(std::move(r));
    }
    std::sort(found.begin(), found.end(), [](const Recovery& a, const Recovery& b) { return a.savedAt > b.savedAt; });
    return found;
}

Project Autosave::load(const Recovery& r) const { return loadProjectFile(r.file.toStdString()); }

void Autosave::discard(const Recovery& r) {
    const auto it = std::find_if(claims_.begin(), claims_.end(), [&](const auto& c) { return c.first == r.session; });
    if (it == claims_.end()) return;  // not ours to delete: its session may still run
    QFile::remove(path(r.session, copySuffix));
    QFile::remove(path(r.session, documentSuffix));
    claims_.erase(it);  // unlocks: removes the lock file
}

void Autosave::release() { claims_.clear(); }

}  // namespace relievo::ui
