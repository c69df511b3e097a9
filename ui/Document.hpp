#pragma once
// The open project: its state, file, modified flag and undo history. Every parameter change
// goes through edit(), which records an undoable snapshot (consecutive edits of the same
// control merge, so a slider drag is one undo step).
#include "core/project/Project.hpp"

#include <QObject>
#include <QString>
#include <QUndoStack>

#include <functional>

namespace relievo::ui {

class Document : public QObject {
    Q_OBJECT
public:
    explicit Document(QObject* parent = nullptr);
    ~Document() override;

    const Project& project() const { return project_; }
    QString filePath() const { return filePath_; }
    bool isModified() const { return !undo_.isClean() || dirtyWithoutUndo_; }
    QUndoStack* undoStack() { return &undo_; }

    // Records `change` applied to a copy of the project as one undo step named `text`.
    // `mergeKey` >= 0 merges with the previous edit of the same key.
    void edit(const QString& text, const std::function<void(Project&)>& change, int mergeKey = -1);

    // Camera and light moves in the viewport: applied without an undo step each mouse event;
    // call commitView() when the drag ends to record one step.
    void setViewWithoutUndo(const OrbitCamera& camera, const Light& light);
    // `mergeKey` >= 0 merges with the previous step of the same key (wheel notches).
    void commitView(const QString& text, int mergeKey = -1);

    // Replaces everything (New, Open): clears history; `path` empty for an unsaved document.
    void reset(const Project& project, const QString& path);
    // A change that is not an undoable edit (relocated input files on open).
    void markModified();
    // Derived values (cache references): changed without an undo step or the modified mark.
    void setDerived(const std::function<void(Project&)>& change);
    // After a successful save.
    void markSaved(const QString& path);

    // Used by undo commands.
    void applySnapshot(const Project& p);

signals:
    void changed();          // any field of the project
    void modelChanged();     // the inputs (images or their options) changed: reload
    void modifiedChanged(bool modified);
    void filePathChanged(const QString& path);

private:
    Project project_;
    QString filePath_;
    QUndoStack undo_;
    bool dirtyWithoutUndo_ = false;
    Project viewStart_;
    bool viewMoving_ = false;
};

}  // namespace relievo::ui
