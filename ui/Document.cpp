#include "ui/Document.hpp"

#include <QCoreApplication>
#include <QUndoCommand>

namespace relievo::ui {

namespace {

class SnapshotCommand : public QUndoCommand {
public:
    SnapshotCommand(Document* doc, const QString& text, Project before, Project after, UndoId merge)
        : QUndoCommand(text), doc_(doc), before_(std::move(before)), after_(std::move(after)), merge_(merge) {}
    void undo() override { doc_->applySnapshot(before_); }
    void redo() override { doc_->applySnapshot(after_); }
    int id() const override { return int(merge_); }
    bool mergeWith(const QUndoCommand* other) override {
        after_ = static_cast<const SnapshotCommand*>(other)->after_;
        // Back where the step started (a slider dragged away and back): QUndoStack drops it.
        setObsolete(after_ == before_);
        return true;
    }

private:
    Document* doc_;
    Project before_, after_;
    UndoId merge_;
};

}  // namespace

Document::Document(QObject* parent) : QObject(parent) {
    connect(&undo_, &QUndoStack::cleanChanged, this, [this] { emit modifiedChanged(isModified()); });
}

Document::~Document() {
    // ~QUndoStack (a member, destroyed after this body) clears a non-clean stack and emits
    // cleanChanged; the listeners (the main window) are already half destroyed by then.
    undo_.blockSignals(true);
}

void Document::applySnapshot(const Project& p) {
    const ChangeSet changes = changeSet(project_, p);
    project_ = p;
    if (!changes.empty()) emit changed(changes);
}

void Document::edit(const QString& text, const std::function<void(Project&)>& change, UndoId merge) {
    Project after = project_;
    change(after);
    if (after == project_) return;  // defaulted ==: every field counts
    // An edit that lands during a camera or light drag (a model load finishing) is its own
    // step: the drag's step, pushed when the drag ends, must not undo it.
    if (viewMoving_) change(viewStart_);
    undo_.push(new SnapshotCommand(this, text, project_, after, merge));
}

void Document::setParameter(Param id, double value) {
    const Parameter& p = parameter(id);
    edit(QCoreApplication::translate("relievo::Parameters", p.label), [&](Project& q) { p.set(q, value); }, p.undo);
}

void Document::setText(Param id, const std::string& value) {
    const Parameter& p = parameter(id);
    edit(QCoreApplication::translate("relievo::Parameters", p.label), [&](Project& q) { p.text(q) = value; }, p.undo);
}

void Document::setViewWithoutUndo(const OrbitCamera& camera, const Light& light) {
    if (!viewMoving_) {
        viewStart_ = project_;
        viewMoving_ = true;
    }
    Project after = project_;
    after.render.camera = camera;
    after.render.light = light;
    applySnapshot(after);
}

void Document::commitView(const QString& text, UndoId merge) {
    if (!viewMoving_) return;
    viewMoving_ = false;
    if (project_ == viewStart_) return;
    // The project already shows the end of the drag: redo() applies it again, changing nothing.
    undo_.push(new SnapshotCommand(this, text, viewStart_, project_, merge));
}

void Document::reset(const Project& project, const QString& path) {
    undo_.clear();
    dirtyWithoutUndo_ = false;
    viewMoving_ = false;
    project_ = project;
    if (filePath_ != path) {
        filePath_ = path;
        emit filePathChanged(path);
    }
    undo_.setClean();
    emit changed(ChangeSet::all());
    emit modifiedChanged(false);
}

void Document::setDerived(const std::function<void(Project&)>& change) {
    Project p = project_;
    change(p);
    if (viewMoving_) change(viewStart_);  // not reverted by undoing a drag in progress
    applySnapshot(p);
}

void Document::markModified() {
    dirtyWithoutUndo_ = true;
    emit modifiedChanged(true);
}

void Document::markSaved(const QString& path) {
    dirtyWithoutUndo_ = false;
    if (filePath_ != path) {
        filePath_ = path;
        emit filePathChanged(path);
    }
    undo_.setClean();
    emit modifiedChanged(false);
}

}  // namespace relievo::ui
