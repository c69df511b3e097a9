#pragma once
// The open project: its state, file, modified flag and undo history. Every parameter change
// goes through edit(), which records an undoable snapshot and announces a typed change set
// (which parameters changed, which derived products that invalidates), so a camera drag
// repaints the view and touches nothing else. Consecutive edits with the same UndoId merge into
// one step (a slider drag), and a merged step that comes back to where it started is dropped
// (Tiled's ChangeValue commands do the same).
#include "core/project/Parameters.hpp"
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

    // Records `change` applied to a copy of the project as one undo step named `text`; nothing
    // when it changes nothing. `merge` other than None merges with the previous step of that id.
    void edit(const QString& text, const std::function<void(Project&)>& change, UndoId merge = UndoId::None);
    // One parameter of the table, with the table's label and undo id.
    void setParameter(Param id, double value);
    void setText(Param id, const std::string& value);

    // Camera and light moves in the viewport: applied without an undo step each mouse event;
    // call commitView() when the drag ends to record one step.
    void setViewWithoutUndo(const OrbitCamera& camera, const Light& light);
    void commitView(const QString& text, UndoId merge = UndoId::None);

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
    // What changed; never emitted for an edit that changed nothing.
    void changed(const relievo::ChangeSet& changes);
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

Q_DECLARE_METATYPE(relievo::ChangeSet)
