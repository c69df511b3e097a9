#include "ui/FileDropEdit.hpp"

#include <QDragEnterEvent>
#include <QMimeData>

namespace relievo::ui {

FileDropEdit::FileDropEdit(QWidget* parent) : QLineEdit(parent) {
    setAcceptDrops(true);
    setReadOnly(true);
    setPlaceholderText(tr("drop an image here"));
}

void FileDropEdit::dragEnterEvent(QDragEnterEvent* e) {
    if (e->mimeData()->hasUrls() && e->mimeData()->urls().size() == 1 && e->mimeData()->urls()[0].isLocalFile())
        e->acceptProposedAction();
}

void FileDropEdit::dropEvent(QDropEvent* e) {
    emit fileDropped(e->mimeData()->urls()[0].toLocalFile());
    e->acceptProposedAction();
}

}  // namespace relievo::ui
