#pragma once
// Crash recovery: while the document has unsaved changes, a copy of it is written every few
// minutes to a recovery folder, with the project's own (atomic) save code; it is removed again
// once the document is saved, brought back to its saved state, or the session ends cleanly.
//
// Each running studio is a *session* with files of its own in the folder:
//   <id>.lock      a QLockFile held for the session's lifetime (PID, host, program)
//   <id>.relievo   the recovery copy (a project file; paths relative to the folder + absolute)
//   <id>.document  the document's own path (empty for an untitled document)
// A recovery copy whose lock nobody holds (its process is gone) is an *orphan*: the work of a
// session that did not end cleanly. The next studio claims it (takes its lock, so two studios
// starting at once do not both restore it) and offers to restore it. Widget-free: the question
// itself is the main window's.
#include "core/project/Project.hpp"

#include <QDateTime>
#include <QObject>
#include <QString>
#include <QTimer>

#include <memory>
#include <vector>

class QLockFile;

namespace relievo::ui {

class Document;

class Autosave : public QObject {
    Q_OBJECT
public:
    // A recovery copy left by a session that did not end cleanly.
    struct Recovery {
        QString session;       // the session id (the files' base name)
        QString file;          // <folder>/<id>.relievo
        QString documentPath;  // the document it is a copy of; empty: untitled
        QDateTime savedAt;     // when it was written
    };

    // $RELIEVO_RECOVERY_DIR when set, else <AppDataLocation>/recovery.
    static QString defaultDirectory();
    static constexpr int defaultIntervalMs = 2 * 60 * 1000;

    Autosave(Document* doc, const QString& directory, QObject* parent = nullptr);
    ~Autosave() override;  // ends the session (see stop())

    QString directory() const { return dir_; }
    // Starts the session: creates the folder and takes the session's lock, then writes a copy every
    // `intervalMs` while the document has changes the last copy lacks. False (errorString() says
    // why) when the folder cannot be made or locked; nothing is written then.
    bool start(int intervalMs = defaultIntervalMs);
    bool running() const { return lock_ != nullptr; }
    // A clean end: removes this session's recovery copy and lock. Idempotent.
    void stop();
    QString errorString() const { return error_; }
    // This session's recovery copy (it exists only while there is unsaved work).
    QString recoveryFile() const;
    // Writes the copy now when the document has unsaved changes the last copy lacks, removes it
    // when the document has none. False (and failed() emitted) when writing fails.
    bool saveNow();

    // Claims every orphan in the folder (newest first): their locks are this object's until
    // discard(), release() or destruction. Works without start().
    std::vector<Recovery> claimOrphans();
    // Reads a claimed copy; throws relievo::Error naming the file and the problem.
    Project load(const Recovery& r) const;
    // Deletes a claimed copy and its lock: the work is restored elsewhere or not wanted.
    void discard(const Recovery& r);
    // Gives up every claim and leaves the copies for a later session.
    void release();

signals:
    void written(const QString& file);
    void failed(const QString& message);

private:
    QString path(const QString& session, const char* suffix) const;
    void removeOwnCopy();
    Document* doc_;
    QString dir_;
    QString session_;
    std::unique_ptr<QLockFile> lock_;
    std::vector<std::pair<QString, std::unique_ptr<QLockFile>>> claims_;
    QTimer timer_;
    bool changed_ = false;  // the document changed since the last copy
    QString error_;
};

}  // namespace relievo::ui
